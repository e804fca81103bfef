// The flight stack as one unit: readings and targets in, actuator commands out.
//
// One control tick, in order (docs/model.md sections 3-7):
//   filter the gyro -> land detector (observers and integrators held at the readings while the robot
//   sits on the ground) -> position loop (at its own slower rate) -> tilt-reference filter ->
//   allocation frame (CoM, or the saw's contact point once contact is sensed: step or blend, with
//   the observer's bumpless shift) -> ESO per axis -> attitude law -> torque limits -> rotor and duct
//   allocation -> the controller's own motor-lag model of what was applied (the ESO's next input).
//
// Pure: Eigen only, no Bullet, no I/O, no clock. The loop owns time and hands in t_s.
#pragma once

#include "common/config_fields.h"
#include "control/allocation.h"
#include "control/attitude_controller.h"
#include "control/eso.h"
#include "control/position_loop.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <optional>
#include <vector>

namespace skyprune::control {

/// How the allocation moves to the saw's contact point once contact is sensed.
enum class AllocationSwitching { Off, Step, Blend };
inline constexpr EnumNames<AllocationSwitching, 3> kAllocationSwitchingNames{
    {{"step", AllocationSwitching::Step}, {"blend", AllocationSwitching::Blend}, {"off", AllocationSwitching::Off}}};
/// The allocation frame in use: the CoM, the contact point, or a blend between them.
enum class AllocationMode { Free, Blend, Contact };
inline constexpr EnumNames<AllocationMode, 3> kAllocationModeNames{
    {{"free", AllocationMode::Free}, {"blend", AllocationMode::Blend}, {"contact", AllocationMode::Contact}}};
inline const char* toString(AllocationMode mode) { return nameOf(kAllocationModeNames, mode); }

struct FlightStackConfig {
  double control_dt_s = 0.002;        ///< control period, > 0
  int position_divisor = 5;           ///< the position loop runs every this many control ticks, >= 1
  double gyro_cutoff_hz = 0.0;        ///< first-order low-pass on the gyro; 0 = off
  double tilt_ref_cutoff_hz = 5.0;    ///< low-pass on the position loop's roll/pitch references; 0 = off
  /// The motor lag the controller assumes for what it applied (the ESO's u); 0 = none.
  double motor_time_constant_s = 0.04;
  Eigen::Vector3d inertia_kgm2{0.45, 0.80, 1.20};  ///< nominal, principal, about the CoM
  double mass_kg = 9.0;                             ///< nominal
  /// Nominal centre of mass in B (the rotor geometry's frame): the airframe's with the tool it
  /// carries. Torques are asked about it (or about the contact); the allocation moves the pitch
  /// moment to B's origin, U_theta,B = U_theta - x_CoM f. Its y and z are left to the observers.
  Eigen::Vector3d com_B_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d contact_point_B_m{0.70, 0.0, -0.12};  ///< r_T, the saw's contact point in B
  /// Each blade's contact point r_T,i in B, blade 0 first (a robot with several saws). Empty: every
  /// blade's is contact_point_B_m. The switch pivots about the mean of the points of the blades in
  /// contact (FlightReadings::contact_blades).
  std::vector<Eigen::Vector3d> blade_contact_points_B_m;
  AllocationSwitching switching = AllocationSwitching::Off;
  double blend_s = 0.0;               ///< Blend: the ramp's length, s
  Eigen::Vector3d torque_limit_Nm = Eigen::Vector3d::Ones();  ///< per axis, about the centre
  EsoConfig eso;                      ///< the observers of [roll, pitch, yaw]
  RotorGeometry rotors = defaultRotorGeometry();  ///< any count (robot.rotors, expanded)
  DuctGeometry ducts;
  PositionLoopConfig position;
  /// Land detector: the robot counts as landed until the position reading rises above this
  /// altitude (m); empty when it starts in the air.
  std::optional<double> landed_below_z_m;
};

/// What the sensors say this tick (never the truth).
struct FlightReadings {
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< attitude sensor
  Eigen::Vector3d gyro_B_radps = Eigen::Vector3d::Zero();    ///< raw gyro
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();           ///< position sensor
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_B_mps2{0.0, 0.0, 9.81};              ///< accelerometer: specific force in B
  bool contact_sensed = false;                               ///< the saw's contact sensor (lagged)
  /// Which blades the (lagged) sensor reports in contact: bit i for blade i. 0 with contact_sensed:
  /// blade 0 (a sensor that does not tell the blades apart).
  unsigned contact_blades = 0;
};

/// Attitude references [roll, pitch, yaw] with their rates and accelerations.
struct AttitudeTargets {
  Eigen::Vector3d angle_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_radps2 = Eigen::Vector3d::Zero();
};

/// What the mission asks for this tick.
struct FlightTargets {
  Eigen::Vector3d p_ref_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ref_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ref_W_mps2 = Eigen::Vector3d::Zero();  ///< feed-forward
  double yaw_rad = 0.0, yaw_rate_radps = 0.0, yaw_accel_radps2 = 0.0;
  /// Tracking missions: roll and pitch references flown directly (the position loop then holds
  /// altitude only). Otherwise the position loop's tilt is flown.
  std::optional<AttitudeTargets> roll_pitch;
  bool hold_pitch_level = false;  ///< the feed loop flies the pitch (feed_pitch_rad) while the ducts push
  double feed_pitch_rad = 0.0;    ///< with hold_pitch_level: the feed's pitch (small: the blade binds past ~0.9 deg)
  double duct_feed_N = 0.0;       ///< duct feed thrust asked of the allocation
};

/// The stack's output: actuator commands, and what it decided on the way (for logs and tests).
struct FlightCommands {
  RotorVector rotor_omega_radps;  ///< one per rotor, rotor 1 first
  double duct_left_N = 0.0, duct_right_N = 0.0;
  AttitudeTargets attitude_ref;                                     ///< what the law was asked
  Eigen::Vector3d torque_B_Nm = Eigen::Vector3d::Zero();            ///< the law's torque after limits
  Eigen::Vector3d eso_disturbance_radps2 = Eigen::Vector3d::Zero(); ///< z3 per axis
  Eigen::Vector3d eso_rate_radps = Eigen::Vector3d::Zero();         ///< z2 per axis
  double collective_N = 0.0;                                        ///< the position loop's lift
  double gamma = 1.0;                                               ///< rotor share of yaw
  bool saturated = false;
  double contact_weight = 0.0;                                      ///< lambda
};

class FlightStack {
 public:
  /// Takes ownership of the attitude law. Throws std::invalid_argument for a bad config.
  FlightStack(const FlightStackConfig& config, std::unique_ptr<AttitudeController> law);

  /// One control tick at time t_s.
  const FlightCommands& update(const FlightReadings& readings, const FlightTargets& targets, double t_s);

  const FlightCommands& commands() const { return out_; }
  /// A failure detector's finding: rotor i now makes scale[i] of its nominal thrust and torque.
  /// The allocation is recomputed with those columns scaled (PX4's ActuatorEffectivenessRotors on
  /// a motor failure); the observers carry on. Throws std::invalid_argument for a bad vector.
  void setRotorEffectiveness(const RotorVector& scale) { allocator_.setRotorEffectiveness(scale); }
  const Allocator& allocator() const { return allocator_; }
  /// Input gains b0 = 1/J of the current allocation frame.
  Eigen::Vector3d b0() const { return inertia_kgm2_.cwiseInverse(); }
  AllocationMode allocationMode() const;
  /// x in B of the point the law's torques are about: the nominal CoM blended towards the contact
  /// point by the contact weight, x_CoM + lambda (x_T - x_CoM), m.
  double torquePointX_m() const;
  /// The contact point r_T the allocation pivots about (or last pivoted about), in B, m: the mean of
  /// the contact points of the blades last sensed in contact.
  const Eigen::Vector3d& contactPoint_B_m() const { return contact_point_B_m_; }
  /// The contact point for these sensed blades (bit i: blade i; 0: blade 0): the mean of their
  /// points (FlightStackConfig::blade_contact_points_B_m), m in B.
  Eigen::Vector3d contactPointOf(unsigned contact_blades) const;
  /// The land detector: the robot still counts as on the ground (observers and integrators held).
  bool landed() const { return maybe_landed_; }
  const AttitudeController& law() const { return *law_; }
  /// Hands the law back (the stack is unusable afterwards): to fly it again in a new stack.
  std::unique_ptr<AttitudeController> releaseLaw() { return std::move(law_); }
  const FlightStackConfig& config() const { return config_; }

 private:
  AttitudeObservation observe(const Eigen::Quaterniond& q_WB, double t_s) const;
  void resetTo(const AttitudeObservation& obs);
  void switchFrame(bool contact_sensed, unsigned contact_blades);
  AttitudeTargets attitudeTargets(const FlightTargets& targets);
  Eigen::Vector3d attitudeTorque(AttitudeObservation& obs);

  FlightStackConfig config_;
  std::unique_ptr<AttitudeController> law_;
  std::array<Eso, 3> eso_;
  PositionLoop position_loop_;
  Allocator allocator_;
  Eigen::Vector3d contact_point_B_m_;   ///< r_T in use (the blades in contact), B
  Eigen::Vector3d inertia_pivot_kgm2_;  ///< nominal inertia about contact_point_B_m_
  double lag_alpha_, gyro_alpha_, tilt_alpha_;

  // Carried from tick to tick.
  Eigen::Vector3d inertia_kgm2_;         ///< current allocation frame
  Eigen::Vector3d gyro_filtered_B_radps_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d tilt_ref_rad_ = Eigen::Vector2d::Zero();
  bool initialised_ = false, tilt_ref_initialised_ = false, maybe_landed_;
  long tick_ = 0;
  PositionLoop::Output position_out_{};
  Eigen::Vector3d applied_torque_Nm_ = Eigen::Vector3d::Zero();      ///< after the lag model
  Eigen::Vector3d unallocated_torque_Nm_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_torque_Nm_ = Eigen::Vector3d::Zero();         ///< the law's last output
  Eigen::Vector3d torque_centre_Nm_ = Eigen::Vector3d::Zero();
  FlightCommands out_;
};

}  // namespace skyprune::control
