// The Bullet glue of the cutting model: finds the blade-branch contact from Bullet's manifolds,
// measures the cut from the bodies' poses, holds the blade in the kerf, applies the forces of the
// pure model (cutting_force.h) at the contact to blade and branch, drives the blade with the motor
// model (saw_motor.h), and decides separation (cut through or snapped) and jams (jam.h).
//
// Geometry each step: the branch axis meets the blade plane at q; the in-plane distance from the
// blade centre c to q gives the depth s = R + D/2 - |q - c| and the feed direction f = (q - c)/|q - c|.
// The kerf forms (kerf_restraint.h): from first touch to the engagement depth the wood holds the
// blade normal to its plane only through walls that grow with depth (a spring-damper between
// airframe and branch at the contact, e k and e c, its rest position where the walls were cut) and
// sideways along the chord only by the wood the rim would have to cut to move, so the blade can
// skate on the bark and the sideways cutting force loads the robot. Once the kerf holds the blade (e = 1), a kerf joint at the contact point locks the blade's
// motion normal to its plane and sideways in it (the kerf walls and the uncut wood), leaving the
// feed and every rotation free: the robot pivots about the contact, as the source paper assumes.
// Both are released at separation, or when the blade backs out. The flange/housing round the hub
// (SawBody's housing) meets the wood at depth R - flange radius and stops the feed: depth_limit.
#pragma once

#include "common/config_fields.h"

#include "cutting/cut_params.h"
#include "cutting/cutting_force.h"
#include "cutting/jam.h"
#include "cutting/saw_motor.h"
#include "cutting/species.h"
#include "cutting/specific_energy.h"
#include "physics/saw_body.h"
#include "physics/tree.h"
#include "physics/world.h"

#include <Eigen/Core>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <BulletDynamics/ConstraintSolver/btTypedConstraint.h>

class btGeneric6DofSpring2Constraint;

namespace skyprune::cutting {


/// What the cut is doing after the last step.
/// What the saw motor is doing (telemetry `saw_state`).
enum class SawState { Off, SpinUp, Running, Cutting, Stalled, Jammed, Coasting };
inline constexpr EnumNames<SawState, 7> kSawStateNames{{{"off", SawState::Off},
                                                        {"spin_up", SawState::SpinUp},
                                                        {"running", SawState::Running},
                                                        {"cutting", SawState::Cutting},
                                                        {"stalled", SawState::Stalled},
                                                        {"jammed", SawState::Jammed},
                                                        {"coasting", SawState::Coasting}}};
/// How the branch came off (summary `cut.separation`), None while it holds.
enum class Separation { None, CutThrough, Snapped };
inline constexpr EnumNames<Separation, 3> kSeparationNames{
    {{"none", Separation::None}, {"cut_through", Separation::CutThrough}, {"snapped", Separation::Snapped}}};

struct CutStatus {
  bool contact = false;          ///< Bullet reports blade-branch contact
  bool engaged = false;          ///< the blade is in the wood (its kerf forming or formed)
  double kerf_engagement = 0.0;  ///< e in [0, 1]: how far the kerf holds the blade
  bool kerf_formed = false;      ///< e reached 1: the kerf joint holds the blade
  double depth_m = 0.0;
  double diameter_m = 0.0;       ///< branch diameter in the blade plane (the last one measured)
  double width_m = 0.0;
  double feed_speed_mps = 0.0;
  double main_force_N = 0.0;     ///< Fx
  double feed_force_N = 0.0;     ///< Fy
  double power_W = 0.0;
  double blade_speed_radps = 0.0;
  double motor_current_A = 0.0;
  double motor_torque_Nm = 0.0;
  double tilt_rad = 0.0;         ///< blade plane against the kerf
  double tilt_limit_rad = 0.0;   ///< binding threshold at the current engaged length
  double brake_Nm = 0.0;         ///< binding / pinch friction on the blade
  double kerf_closure_m = 0.0;
  double ligament_stress_Pa = 0.0;
  SawState saw_state = SawState::Off;
  CutFailure failure = CutFailure::None;
  std::optional<double> first_contact_s, separation_s, failure_s;
  Separation separation = Separation::None;
  bool separated() const { return separation != Separation::None; }
  double peak_main_force_N = 0.0;
  std::optional<double> min_blade_speed_radps;  ///< while engaged
};

class CutEngine {
 public:
  CutEngine(physics::World& world, physics::SawBody& saw, physics::Tree& tree, const CutEngineParams& p);
  ~CutEngine();
  CutEngine(const CutEngine&) = delete;
  CutEngine& operator=(const CutEngine&) = delete;

  void setMotorEnabled(bool on) { motor_on_ = on && status_.failure == CutFailure::None; }
  /// The mission advanced past the branch without touching it.
  void markMissed(double t_s) { fail(CutFailure::Missed, t_s); }
  /// Forces and torques for the coming step (call before World::step).
  void beforeStep(double t_s, double dt_s);
  /// Contact, engagement, separation, failure after the step (call after World::step).
  void afterStep(double t_s);
  /// Another blade on the same arm separated this engine's branch (`how`, at t_s; call after every
  /// engine's afterStep): this blade lets go of its kerf and takes the branch's separation as its
  /// own; a blade that had cut into the wood sits in its kerf of the stump until clear of it, as
  /// after a separation of its own. No-op once separated.
  void branchSeparatedBy(double t_s, Separation how);
  const CutStatus& status() const { return status_; }
  const CutEngineParams& params() const { return p_; }

 private:
  struct Geometry {
    bool valid = false;
    double depth_m = 0.0, diameter_m = 0.0, along_m = 0.0;
    int segment = 0;  ///< the branch's segment the blade plane crosses (physics::Tree::segmentAt)
    Eigen::Vector3d feed_W = Eigen::Vector3d::UnitX();
    Eigen::Vector3d contact_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d cut_centre_W = Eigen::Vector3d::Zero();
  };
  Geometry measure() const;
  /// beforeStep's stages while the blade is in the wood: the cutting forces on blade and branch and
  /// the forming kerf's hold (returns the forces), the jams' brake on the blade (tilt, closure; sets
  /// their status), and the motor's spin torque with every brake.
  CuttingForces applyCuttingForces(const Geometry& g, double omega, double dt_s);
  double jamBrake_Nm(const Geometry& g, const CuttingForces& cf);
  void driveMotor(double omega, double brake_Nm, double dt_s);
  void engage(const Geometry& g, double t_s);
  /// The kerf holds the blade: the joint that locks it sideways and normal to its plane.
  void lockKerf(const Geometry& g);
  /// While the kerf forms: the contact point's offset from the kerf's origin in the kerf frame
  /// (x feed, y sideways in the blade plane, z normal to it), the relative velocity there in the
  /// same frame, and the point in W.
  struct KerfOffset {
    Eigen::Vector3d d_K_m, v_K_mps, p_W_m;
    Eigen::Matrix3d R_WK;
  };
  KerfOffset kerfOffset() const;
  void holdWalls(const KerfOffset& k, double stiffness_Npm, double damping_Nspm);
  /// The blade leaves the wood: the kerf joint and the forming kerf's hold let go. With
  /// keep_kerf (the blade backed out of a branch that holds) the kerf stays in the wood as cut, to
  /// be taken up again if the blade re-enters it (engage).
  void release(bool keep_kerf = false);
  /// A blade re-entering at g is in the kerf kept from before: the same segment, its plane within
  /// half a kerf width of the kerf's.
  bool reentersKeptKerf(const Geometry& g) const;
  /// The contact point's offset (m) normal to the kerf's plane from where the kerf was first cut.
  double offsetFromKerfPlane_m() const;
  /// The bodies of the branch at a cut on segment i: that segment and the wood either side (the
  /// segments before and after it, or the root), where a blade on a joint or a tilted section is
  /// as well. One body for a rigid branch.
  std::vector<btRigidBody*> woodAt(int segment);
  bool bladeTouchesWoodAt(int segment);
  void fail(CutFailure f, double t_s);

  physics::World& world_;
  physics::SawBody& saw_;
  physics::Tree& tree_;
  CutEngineParams p_;
  SawMotor motor_model_;
  bool contact_at_step_start_ = false;  ///< the blade touched the branch as the step began
  bool blade_in_kerf_ = false;          ///< after separation, until the blade is clear of the stump
  bool motor_on_ = false;
  std::unique_ptr<btGeneric6DofSpring2Constraint> kerf_;
  /// On a bending branch, the wood's resistance to the feed and, while the kerf forms, to sideways
  /// motion, as rows of the constraint solver: motors at the contact along the feed and sideways
  /// in the blade plane, target relative speed 0, each at most its force. Applied as forces, they
  /// would throw a light segment past the blade within one step (each acts as a damper whose
  /// c dt / m is far above 1 for a twig: the relative speed flips sign every step); solved with the
  /// step, each holds back at most what stops the relative motion, so the wood never outruns the
  /// blade that pushes it.
  std::unique_ptr<btGeneric6DofSpring2Constraint> feed_row_;
  void holdInSolver(const Geometry& g, double feed_force_N, double side_force_N);
  btJointFeedback feed_feedback_{};                 ///< what the feed row applied in the last step
  Eigen::Vector3d feed_row_axis_W_ = Eigen::Vector3d::UnitX();
  double feed_applied_N_ = 0.0;                      ///< its force along the feed, last step
  std::unique_ptr<btGeneric6DofSpring2Constraint> walls_row_;  ///< the forming kerf's walls, a solver spring
  Eigen::Vector3d axis_at_engagement_W_ = Eigen::Vector3d::UnitZ();
  // The forming kerf, from first touch until it holds the blade.
  Eigen::Vector3d contact_B_m_ = Eigen::Vector3d::Zero();        ///< the contact point, airframe frame
  Eigen::Vector3d kerf_origin_branch_m_ = Eigen::Vector3d::Zero();  ///< the same point at first touch, branch frame
  Eigen::Matrix3d R_branch_K_ = Eigen::Matrix3d::Identity();      ///< kerf frame in the branch frame
  double walls_rest_z_m_ = 0.0;  ///< the walls' rest position normal to the blade plane, kerf frame
  Eigen::Vector3d axis_rest_branch_ = Eigen::Vector3d::UnitZ();  ///< the walls' normal, branch frame
  double deepest_m_ = 0.0;  ///< deepest depth cut so far: the kerf's bottom; wood above it is gone
  bool kerf_kept_ = false;  ///< the blade backed out of a kerf that stays in the wood (its members above)
  int kept_segment_ = -1;   ///< the segment that kerf is in
  double advance_rate_mps_ = 0.0;  ///< the kerf bottom's advance, averaged over a blade revolution
  std::array<double, 2> kerf_band_m_{0.0, 0.0};  ///< the blade plane's offsets cut so far (min, max)
  int segment_ = -1;  ///< the segment the cut acts on, from first touch until released
  std::vector<btRigidBody*> kerf_neighbours_;  ///< segments beside it the airframe passes through
  CutStatus status_;
};

}  // namespace skyprune::cutting
