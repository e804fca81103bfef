// Scenario and robot configuration: plain structs with SI defaults, one place for every number.
//
// Each struct lists its keys once, in `fields(V&)`: the same list drives the YAML reader (with
// validation and unknown-key rejection, see config_io.h) and the writer of the expanded
// scenario.yaml. Units are in the key names; angles in scenario files are radians unless the key
// says `_deg`. Defaults are listed in docs/model.md section 10; "(assumed)" marks numbers the
// source paper does not give.
#pragma once

#include "sim/exit_status.h"
#include "common/config_fields.h"
#include "common/rotor_spec.h"
#include "control/eso.h"
#include "control/feed_controller.h"
#include "control/flight_stack.h"
#include "cutting/cut_params.h"
#include "cutting/cutting_force.h"
#include "cutting/saw_motor.h"
#include "cutting/specific_energy.h"
#include "control/mpc.h"
#include "control/nftsm.h"
#include "control/px4_pid.h"
#include "sim/missions/flight_params.h"
#include "sim/missions/job_params.h"
#include "sim/missions/single_cut_params.h"
#include "sim/tree_generator.h"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace skyprune::sim {

// Range, EnumNames and checkFields come from common/config_fields.h; the controller sections are
// the control module's own config structs.

// ---------------------------------------------------------------- robot (assets/robots/*.yaml)



struct DragConfig {
  Eigen::Vector3d linear_Nspm{0.25, 0.25, 0.4};       ///< per body axis, N/(m/s) (assumed)
  Eigen::Vector3d quadratic_Ns2pm2{0.15, 0.15, 0.3};  ///< per body axis, N/(m/s)^2 (assumed)
  Eigen::Vector3d angular_Nmspr{0.02, 0.02, 0.02};    ///< rotational damping, N m/(rad/s) (assumed)
  template <class V> void fields(V& v) {
    v.field("linear_Nspm", linear_Nspm, Range::nonNegative());
    v.field("quadratic_Ns2pm2", quadratic_Ns2pm2, Range::nonNegative());
    v.field("angular_Nmspr", angular_Nmspr, Range::nonNegative());
  }
};

/// One saw on the cutter arm (robot file `saw:`, or an item of `saws:`): its meshes and where it
/// sits, its spin, the blade's cutting geometry and its own motor (the cutting module's own configs,
/// read from the same flat mapping).
struct SawConfig {
  std::string blade_mesh;                       ///< blade mesh (blade frame), relative to the robot file
  std::string blade_marks_mesh;  ///< optional, video only: teeth/stripe/nut drawn on the blade (blade frame)
  double blade_mesh_scale = 1.0;  ///< metres per mesh unit of both blade meshes (0.001: millimetres)
  Eigen::Vector3d blade_centre_m{0.625, 0.0, -0.12};  ///< in B; contact at centre + R along x_B in the blade plane
  /// The spin axis in B, a direction (normalised where it is used) within 60 deg of +z_B: the blade
  /// plane is normal to it. Default z_B, a blade level with the airframe; tilted, the plane turns
  /// with it (docs/model.md, "Tilted blades").
  Eigen::Vector3d spin_axis_B{0.0, 0.0, 1.0};
  /// Its spin seen from above (about +spin_axis_B): ccw, the source paper's, or cw (the blade frame
  /// is then turned half a turn about the blade's x, its z along -spin_axis_B; the cutting model is
  /// the same in that frame).
  RotorSpin spin = RotorSpin::Ccw;
  double blade_mass_kg = 0.25;
  cutting::SawGeometry blade;     ///< radius, teeth, kerf, plate
  cutting::SawMotorConfig motor;  ///< supply, Kv, resistance, current limit, inertia, friction, stall
  template <class V> void fields(V& v) {
    v.path("blade_mesh", blade_mesh);
    v.path("blade_marks_mesh", blade_marks_mesh);
    v.field("blade_mesh_scale", blade_mesh_scale, Range::closed(1e-6, 1e3));
    v.field("blade_centre_m", blade_centre_m);
    v.field("spin_axis_B", spin_axis_B);
    v.choice("spin", spin, kRotorSpinNames);
    v.field("blade_mass_kg", blade_mass_kg, Range::positive());
    blade.fields(v);
    motor.fields(v);
  }
};

/// The most saws a robot may carry.
inline constexpr std::size_t kMaxSaws = 4;

/// What the robot draws from its battery (robot file `power:`): the rotors' shaft power k_m w^3 per
/// rotor and the saw motor's electrical power, through one motor-and-ESC efficiency; the ducts at a
/// constant electrical power per newton; the avionics at a constant power (docs/model.md, "Energy").
struct PowerConfig {
  double battery_capacity_Wh = 222.0;   ///< 6S 10 Ah (assumed)
  double motor_esc_efficiency = 0.8;    ///< shaft (or saw) power / electrical power (assumed)
  double duct_W_per_N = 12.0;           ///< electrical power per newton of duct thrust (assumed, EDF)
  double avionics_W = 15.0;             ///< flight computer, sensors, radio (assumed)
  template <class V> void fields(V& v) {
    v.field("battery_capacity_Wh", battery_capacity_Wh, Range::positive());
    v.field("motor_esc_efficiency", motor_esc_efficiency, {0.0, 1.0, true});
    v.field("duct_W_per_N", duct_W_per_N, Range::nonNegative());
    v.field("avionics_W", avionics_W, Range::nonNegative());
  }
};

struct RobotConfig {
  std::string name = "pruner";
  double mass_kg = 9.0;
  Eigen::Vector3d inertia_kgm2{0.45, 0.80, 1.20};  ///< principal, about the CoM, body axes
  std::string mesh;  ///< collision mesh file (required); relative to the file that names it
  double mesh_scale = 1.0;  ///< metres per mesh unit (0.001 for a mesh in millimetres), physics and video
  /// Optional, video only: one propeller in its rotor frame (hub at the origin, z = spin axis), parts
  /// "propeller" and "blur_disc". With it, the video draws each rotor's propeller at its simulated
  /// angle inside its translucent disc, in place of the airframe's rotor parts.
  std::string propeller_mesh;
  double propeller_mesh_scale = 1.0;  ///< metres per mesh unit of propeller_mesh (0.001: millimetres)
  Eigen::Vector3d contact_point_m{0.70, 0.0, -0.12};  ///< r_T, saw contact point in B
  RotorsConfig rotors;  ///< a layout with shared coefficients, or a list (common/rotor_spec.h)
  DuctSpec ducts;
  DragConfig drag;
  /// The saws, blade 0 first (robot file `saws:` a list, or `saw:` for one; none for a robot that
  /// only flies). Blade 0 is the one the contract's telemetry columns and summary describe.
  std::vector<SawConfig> saws{SawConfig{}};
  PowerConfig power;
  /// Blade 0 (precondition: the robot has a saw; missions that cut check it at load).
  SawConfig& saw() { return saws.at(0); }
  const SawConfig& saw() const { return saws.at(0); }
  template <class V> void fields(V& v) {
    v.field("name", name);
    v.field("mass_kg", mass_kg, Range::positive());
    v.field("inertia_kgm2", inertia_kgm2, Range::positive());
    v.path("mesh", mesh);
    v.field("mesh_scale", mesh_scale, Range::closed(1e-6, 1e3));
    v.path("propeller_mesh", propeller_mesh);
    v.field("propeller_mesh_scale", propeller_mesh_scale, Range::closed(1e-6, 1e3));
    v.field("contact_point_m", contact_point_m);
    v.section("rotors", rotors);
    v.section("ducts", ducts);
    v.section("drag", drag);
    v.saws("saw", "saws", saws);
    v.section("power", power);
  }
};

// ---------------------------------------------------------------- scenario

struct PhysicsConfig {
  double rate_hz = 1000.0;
  double gravity_mps2 = 9.81;
  int solver_iterations = 10;  ///< Bullet's sequential-impulse iterations per step (its default 10)
  /// Branches bend (docs/model.md, "Branches that bend"): a chain of this many rigid segments with
  /// spring joints, its first mode damped at this ratio (assumed). false: one rigid body each.
  bool branch_bending = false;
  int branch_segments = 8;
  double branch_damping_ratio = 0.05;
  template <class V> void fields(V& v) {
    // 500 Hz to 10 kHz: every shipped scenario passes its checks at both ends (tests/CMakeLists.txt,
    // scenario.all_at_physics_*); at 20 kHz job_piece_onto_line's piece misses the line's clearance.
    v.field("rate_hz", rate_hz, Range::closed(500.0, 10000.0));
    v.field("gravity_mps2", gravity_mps2, Range::nonNegative());
    v.field("solver_iterations", solver_iterations, 1, 100);
    v.field("branch_bending", branch_bending);
    v.field("branch_segments", branch_segments, 1, 64);
    v.field("branch_damping_ratio", branch_damping_ratio, Range::closed(0.0, 1.0));
  }
};

/// Plant/model mismatch: the simulated body differs from what the controllers assume.
struct PlantConfig {
  double inertia_scale = 1.0;  ///< true J = scale * robot J (controllers keep the robot's J)
  double mass_scale = 1.0;     ///< true m = scale * robot m
  template <class V> void fields(V& v) {
    v.field("inertia_scale", inertia_scale, Range::closed(0.2, 5.0));
    v.field("mass_scale", mass_scale, Range::closed(0.2, 5.0));
  }
};





struct PositionSection {
  Eigen::Vector3d pos_p{1.0, 1.0, 1.5};
  Eigen::Vector3d vel_p{2.0, 2.0, 4.0};
  Eigen::Vector3d vel_i{0.4, 0.4, 1.0};
  double max_speed_xy_mps = 2.0;
  double max_speed_z_mps = 1.5;
  double max_tilt_deg = 20.0;
  double attitude_ref_cutoff_hz = 5.0;  ///< low-pass on the roll/pitch references it hands down; 0 = off
  double rate_hz = 100.0;  ///< the outer loop's rate (position readings come at 50 Hz); divides controller.rate_hz
  template <class V> void fields(V& v) {
    v.field("rate_hz", rate_hz, Range::closed(1.0, 20000.0));
    v.field("pos_p", pos_p, Range::nonNegative());
    v.field("vel_p", vel_p, Range::nonNegative());
    v.field("vel_i", vel_i, Range::nonNegative());
    v.field("max_speed_xy_mps", max_speed_xy_mps, Range::positive());
    v.field("max_speed_z_mps", max_speed_z_mps, Range::positive());
    v.field("max_tilt_deg", max_tilt_deg, {0.0, 60.0, true});
    v.field("attitude_ref_cutoff_hz", attitude_ref_cutoff_hz, Range::nonNegative());
  }
};

/// A plugin's own numbers, `controller.plugin_params: {name: value, ...}`, in the order of the file.
/// Units are the plugin's to define. A later source (--set) updates a name in place or appends it;
/// null clears the list.
using PluginParams = std::vector<std::pair<std::string, double>>;

enum class ControllerType { Nftsm, Mpc, Pid, Plugin };
inline constexpr EnumNames<ControllerType, 4> kControllerTypeNames{{{"nftsm", ControllerType::Nftsm},
                                                                    {"mpc", ControllerType::Mpc},
                                                                    {"pid", ControllerType::Pid},
                                                                    {"plugin", ControllerType::Plugin}}};

struct ControllerConfig {
  ControllerType type = ControllerType::Nftsm;  ///< nftsm | mpc | pid | plugin
  /// type plugin: the shared library with the attitude law (control/attitude_controller.h),
  /// relative to the scenario file. Required with type plugin, an error with any other type.
  std::string plugin;
  /// Where `plugin` was set ("file:line", or the --set), for the loader's errors. Not a key.
  std::string plugin_where;
  PluginParams plugin_params;  ///< type plugin only (an error with any other type)
  double rate_hz = 500.0;      ///< attitude loop; must divide physics.rate_hz
  double gyro_cutoff_hz = 0.0;   ///< first-order low-pass on the gyro before the rate feedback; 0 = off
  /// Wall-clock limit on one call of the attitude law (`skyprune run` supervises it): a law that has
  /// not returned after this long is stopped and the run ends as controller_error.
  double timeout_ms = 2000.0;
  control::EsoConfig eso;
  control::NftsmConfig nftsm;
  control::MpcConfig mpc;
  control::Px4PidConfig pid;
  PositionSection position;
  template <class V> void fields(V& v) {
    v.choice("type", type, kControllerTypeNames);
    v.path("plugin", plugin, &plugin_where);
    v.field("plugin_params", plugin_params);
    v.field("rate_hz", rate_hz, Range::closed(50.0, 20000.0));
    v.field("gyro_cutoff_hz", gyro_cutoff_hz, Range::nonNegative());
    v.field("timeout_ms", timeout_ms, Range::closed(1.0, 3.6e6));
    v.section("eso", eso);
    v.section("nftsm", nftsm);
    v.section("mpc", mpc);
    v.section("pid", pid);
    v.section("position", position);
  }
};

struct GyroConfig {
  double rate_hz = 1000.0;
  double noise_std_radps = 0.002;   ///< white noise per sample
  double bias_std_radps = 0.001;    ///< constant bias drawn once per run
  template <class V> void fields(V& v) {
    v.field("rate_hz", rate_hz, Range::positive());
    v.field("noise_std_radps", noise_std_radps, Range::nonNegative());
    v.field("bias_std_radps", bias_std_radps, Range::nonNegative());
  }
};

struct AttitudeSensorConfig {
  double rate_hz = 250.0;
  double noise_std_rad = 0.0005;
  template <class V> void fields(V& v) {
    v.field("rate_hz", rate_hz, Range::positive());
    v.field("noise_std_rad", noise_std_rad, Range::nonNegative());
  }
};

/// The IMU's accelerometer (specific force in B); see physics::AccelerometerParams for the numbers.
struct AccelerometerConfig {
  double rate_hz = 1000.0;
  double noise_std_mps2 = 0.015;  ///< white noise per sample (ICM-42688-P class, 70 ug/sqrt(Hz))
  double bias_std_mps2 = 0.005;   ///< constant bias drawn once per run (assumed: left after in-flight calibration)
  template <class V> void fields(V& v) {
    v.field("rate_hz", rate_hz, Range::positive());
    v.field("noise_std_mps2", noise_std_mps2, Range::nonNegative());
    v.field("bias_std_mps2", bias_std_mps2, Range::nonNegative());
  }
};

struct PositionSensorConfig {
  double rate_hz = 50.0;
  double noise_std_m = 0.005;
  double velocity_noise_std_mps = 0.01;
  template <class V> void fields(V& v) {
    v.field("rate_hz", rate_hz, Range::positive());
    v.field("noise_std_m", noise_std_m, Range::nonNegative());
    v.field("velocity_noise_std_mps", velocity_noise_std_mps, Range::nonNegative());
  }
};

struct SensorsConfig {
  GyroConfig gyro;
  AttitudeSensorConfig attitude;
  PositionSensorConfig position;
  AccelerometerConfig accelerometer;
  template <class V> void fields(V& v) {
    v.section("gyro", gyro);
    v.section("attitude", attitude);
    v.section("position", position);
    v.section("accelerometer", accelerometer);
  }
};

struct ContactDetectionConfig {
  double lag_s = 0.05;
  template <class V> void fields(V& v) { v.field("lag_s", lag_s, Range::closed(0.0, 2.0)); }
};

/// The branch to cut and where it grows (docs/model.md section 9). Unset sizes follow the allometry.
struct BranchConfig {
  double diameter_m = 0.045;
  std::string species = "eucalyptus";        ///< a name in the species table
  std::string species_where;                 ///< where species was set ("file:line", a --set; "" for the default)
  std::optional<double> length_m;            ///< default: allometry, 1.02 D[cm]^0.78 m
  std::optional<double> mass_kg;             ///< default: allometry, 0.043 D[cm]^2.79 kg
  std::optional<double> tip_diameter_m;      ///< default: D / 3
  double lean_deg = 10.0;                    ///< from vertical, about +y; positive leans away from the robot
  double cut_height_m = 0.5;                 ///< cut this far up the branch from its base
  Eigen::Vector3d base_m{1.5, 0.0, 2.0};     ///< where the branch leaves the limb, W
  std::string mesh;                          ///< optional branch mesh (base at origin, axis +z)
  double mesh_scale = 1.0;                   ///< metres per mesh unit of `mesh` (0.001: millimetres)
  template <class V> void fields(V& v) {
    v.field("diameter_m", diameter_m, {0.0, 0.3, true});
    v.tableName("species", species, &species_where);
    v.field("length_m", length_m, Range::positive());
    v.field("mass_kg", mass_kg, Range::positive());
    v.field("tip_diameter_m", tip_diameter_m, Range::positive());
    v.field("lean_deg", lean_deg, Range::closed(-45.0, 45.0));
    v.field("cut_height_m", cut_height_m, Range::positive());
    v.field("base_m", base_m);
    v.path("mesh", mesh);
    v.field("mesh_scale", mesh_scale, Range::closed(1e-6, 1e3));
  }
};

/// One branch of a pruning job's tree (tree.branches[]): it leaves its limb at height_m, limb_length_m
/// out from the trunk axis towards azimuth_deg (about +z from +x_W), and leans by lean_deg towards
/// the trunk (positive) or away from it; the robot comes at it from outside, facing the trunk.
struct TreeBranchConfig {
  double diameter_m = 0.03;
  std::string species = "eucalyptus";    ///< a name in the species table
  std::string species_where;             ///< where species was set ("file:line", a --set; "" for the default)
  double height_m = 2.0;                 ///< the branch's base above the ground
  double azimuth_deg = 0.0;              ///< direction from the trunk axis to the branch's base
  double lean_deg = 10.0;                ///< from vertical; positive leans towards the trunk
  double cut_height_m = 0.4;             ///< cut this far up the branch from its base
  std::optional<double> length_m;        ///< default: allometry, 1.02 D[cm]^0.78 m
  std::optional<double> mass_kg;         ///< default: allometry, 0.043 D[cm]^2.79 kg
  std::optional<double> tip_diameter_m;  ///< default: D / 3
  std::string mesh;                      ///< optional branch mesh (base at origin, axis +z)
  double mesh_scale = 1.0;               ///< metres per mesh unit of `mesh` (0.001: millimetres)
  /// Not a scenario key: a mission that plans the job's approaches (clear_corridor) turns the
  /// robot's heading at this branch by this much (rad, about +z) from facing the trunk. Unset: the
  /// robot comes straight in from outside, facing the trunk.
  std::optional<double> approach_offset_rad;
  template <class V> void fields(V& v) {
    v.field("diameter_m", diameter_m, {0.0, 0.3, true});
    v.tableName("species", species, &species_where);
    v.field("height_m", height_m, {0.3, 30.0, false});
    v.field("azimuth_deg", azimuth_deg, Range::closed(-360.0, 360.0));
    v.field("lean_deg", lean_deg, Range::closed(-45.0, 45.0));
    v.field("cut_height_m", cut_height_m, Range::positive());
    v.field("length_m", length_m, Range::positive());
    v.field("mass_kg", mass_kg, Range::positive());
    v.field("tip_diameter_m", tip_diameter_m, Range::positive());
    v.path("mesh", mesh);
    v.field("mesh_scale", mesh_scale, Range::closed(1e-6, 1e3));
  }
};

/// A pruning job's tree: a trunk with a limb to each branch (mission.type pruning_job).
struct TreeConfig {
  Eigen::Vector3d trunk_base_m{0.0, 0.0, 0.0};  ///< where the trunk axis meets the ground, W
  double trunk_diameter_m = 0.30;
  double limb_length_m = 0.8;                   ///< trunk axis to each branch's base
  std::vector<TreeBranchConfig> branches;
  /// Branches placed by a seed (sim/tree_generator.h), after the listed ones (mission.type
  /// clear_corridor; generator.branches 0: none).
  TreeGeneratorConfig generator;
  template <class V> void fields(V& v) {
    v.field("trunk_base_m", trunk_base_m);
    v.field("trunk_diameter_m", trunk_diameter_m, Range::closed(0.02, 3.0));
    v.field("limb_length_m", limb_length_m, Range::closed(0.1, 10.0));
    v.list("branches", branches);
    v.section("generator", generator);
  }
};

/// A power line near the tree: a polyline of conductor (points_m, W) and the clearance nothing may
/// come within (the robot's collision shape, a falling piece).
struct PowerLineConfig {
  std::vector<Eigen::Vector3d> points_m;  ///< two or more points; none: no line
  double clearance_m = 1.0;
  template <class V> void fields(V& v) {
    v.field("points_m", points_m);
    v.field("clearance_m", clearance_m, Range::nonNegative());
  }
};

/// The clearance a line crew keeps branches out of (mission.type clear_corridor): every point of a
/// branch's surface within clearance_m of a span of power_line.points_m intrudes. It is the
/// vegetation's clearance, at least power_line.clearance_m (which nothing may enter while flying).
struct CorridorConfig {
  double clearance_m = 2.0;
  double cut_margin_m = 0.2;  ///< the cut is this much farther from the line than the clearance
  /// The stump left on the parent is at least this long (a cut flush with the parent wounds it).
  double stub_m = 0.1;
  template <class V> void fields(V& v) {
    v.field("clearance_m", clearance_m, Range::closed(0.0, 50.0));
    v.field("cut_margin_m", cut_margin_m, Range::closed(0.0, 5.0));
    v.field("stub_m", stub_m, Range::closed(0.0, 5.0));
  }
};

/// The cutting model's options (docs/model.md section 8).
struct CuttingConfig {
  std::string species_file;         ///< wood species table (YAML); required for a cut
  cutting::CutEngineParams engine;  ///< the cutting model's keys (cutting::CutEngineParams::fields)
  template <class V> void fields(V& v) {
    v.path("species_file", species_file);
    engine.fields(v);
  }
};

/// The registered mission types' names (sim/missions/registry.cpp): the choices of mission.type.
std::vector<std::string> missionTypeNames();

/// The keys of a mission type registered by a program of its own (sim::registerMission with
/// missionKeys<P>() for a P that is none of MissionConfig's bases): one P, copied with the scenario.
class OwnMissionParams {
 public:
  OwnMissionParams() = default;
  OwnMissionParams(const OwnMissionParams& o) : p_(o.p_ ? o.p_->clone() : nullptr) {}
  OwnMissionParams& operator=(const OwnMissionParams& o) {
    if (this != &o) p_ = o.p_ ? o.p_->clone() : nullptr;
    return *this;
  }
  OwnMissionParams(OwnMissionParams&&) noexcept = default;
  OwnMissionParams& operator=(OwnMissionParams&&) noexcept = default;
  ~OwnMissionParams() = default;
  /// The P held, made with P's defaults when none is (one of another type is replaced).
  template <class P> P& get() {
    auto* held = dynamic_cast<Held<P>*>(p_.get());
    if (held == nullptr) {
      auto made = std::make_unique<Held<P>>();
      held = made.get();
      p_ = std::move(made);
    }
    return held->value;
  }
  /// The P held, or P's defaults when none is.
  template <class P> const P& get() const {
    if (const auto* held = dynamic_cast<const Held<P>*>(p_.get())) return held->value;
    static const P defaults{};
    return defaults;
  }

 private:
  struct Base {
    virtual ~Base() = default;
    virtual std::unique_ptr<Base> clone() const = 0;
  };
  template <class P> struct Held final : Base {
    P value;
    std::unique_ptr<Base> clone() const override { return std::make_unique<Held>(*this); }
  };
  std::unique_ptr<Base> p_;
};

class FieldReader;
class FieldWriter;
struct MissionConfig;
/// The keys of mission type `type` read from (or written to) the mission section: the type's own,
/// as registered (sim/missions/mission.h, MissionKind::keys).
void readMissionKeys(const std::string& type, FieldReader& v, MissionConfig& m);
void writeMissionKeys(const std::string& type, FieldWriter& v, MissionConfig& m);

/// The `mission` section: `type`, then the keys that type owns and no others (an other type's key is
/// an unknown key). Each type's keys are a struct of its own (sim/missions/*_params.h); the shipped
/// types' are bases here, so that a mission reads them as s.mission.KEY.
struct MissionConfig : PointMissionParams, PathMissionParams, CutMissionParams, JobMissionParams {
  std::string type = "tracking";  ///< a registered mission type: tracking | hover | path | cut | pruning_job
  OwnMissionParams own;           ///< the keys of a program's own mission type (OwnMissionParams::get)
  template <class V> void fields(V& v) {
    v.choice("type", type, missionTypeNames());
    if constexpr (std::is_same_v<V, FieldReader>) {
      readMissionKeys(type, v, *this);
    } else if constexpr (std::is_same_v<V, FieldWriter>) {
      writeMissionKeys(type, v, *this);
    } else {
      static_assert(sizeof(V) == 0, "mission keys: a visitor of its own needs its entry in MissionKeys");
    }
  }
};

struct InitialConfig {
  Eigen::Vector3d position_m{0.0, 0.0, 2.0};
  double yaw_rad = 0.0;
  bool on_ground = false;  ///< start resting on the ground with rotors idle (take-off)
  template <class V> void fields(V& v) {
    v.field("position_m", position_m);
    v.field("yaw_rad", yaw_rad);
    v.field("on_ground", on_ground);
  }
};

/// One axis of the attitude reference: a constant, a step or a sine (plus offset).
enum class ReferenceType { Constant, Step, Sine };
inline constexpr EnumNames<ReferenceType, 3> kReferenceTypeNames{
    {{"constant", ReferenceType::Constant}, {"step", ReferenceType::Step}, {"sine", ReferenceType::Sine}}};

struct AxisReference {
  ReferenceType type = ReferenceType::Constant;  ///< constant | step | sine
  double value_rad = 0.0;         ///< constant and step: the value (step: after at_s)
  double at_s = 0.0;              ///< step time
  double amplitude_rad = 0.0;     ///< sine
  double frequency_hz = 0.0;      ///< sine
  double phase_rad = 0.0;         ///< sine
  double fade_in_s = 0.0;         ///< sine: amplitude eased in over this time (smoothstep), 0 = none
  double offset_rad = 0.0;        ///< added to every type
  template <class V> void fields(V& v) {
    v.choice("type", type, kReferenceTypeNames);
    v.field("value_rad", value_rad, Range::closed(-3.2, 3.2));
    v.field("at_s", at_s, Range::nonNegative());
    v.field("amplitude_rad", amplitude_rad, Range::closed(-1.5, 1.5));
    v.field("frequency_hz", frequency_hz, Range::closed(0.0, 50.0));
    v.field("phase_rad", phase_rad);
    v.field("fade_in_s", fade_in_s, Range::nonNegative());
    v.field("offset_rad", offset_rad, Range::closed(-3.2, 3.2));
  }
};

struct ReferenceConfig {
  AxisReference roll, pitch, yaw;
  template <class V> void fields(V& v) {
    v.section("roll", roll);
    v.section("pitch", pitch);
    v.section("yaw", yaw);
  }
};

struct TorqueStep {
  double start_s = 0.0;
  double end_s = 1e9;
  Eigen::Vector3d torque_Nm{0.0, 0.0, 0.0};  ///< body frame
  template <class V> void fields(V& v) {
    v.field("start_s", start_s, Range::nonNegative());
    v.field("end_s", end_s, Range::nonNegative());
    v.field("torque_Nm", torque_Nm, Range::closed(-200.0, 200.0));
  }
};

struct TorqueSine {
  double start_s = 0.0;
  double end_s = 1e9;
  Eigen::Vector3d amplitude_Nm{0.0, 0.0, 0.0};  ///< body frame
  double frequency_hz = 1.0;
  double phase_rad = 0.0;
  template <class V> void fields(V& v) {
    v.field("start_s", start_s, Range::nonNegative());
    v.field("end_s", end_s, Range::nonNegative());
    v.field("amplitude_Nm", amplitude_Nm, Range::closed(-200.0, 200.0));
    v.field("frequency_hz", frequency_hz, Range::closed(0.0, 100.0));
    v.field("phase_rad", phase_rad);
  }
};

struct WindConfig {
  Eigen::Vector3d velocity_mps{0.0, 0.0, 0.0};      ///< mean, world frame
  Eigen::Vector3d gust_amplitude_mps{0.0, 0.0, 0.0};
  double gust_frequency_hz = 0.5;
  template <class V> void fields(V& v) {
    v.field("velocity_mps", velocity_mps, Range::closed(-30.0, 30.0));
    v.field("gust_amplitude_mps", gust_amplitude_mps, Range::closed(-30.0, 30.0));
    v.field("gust_frequency_hz", gust_frequency_hz, Range::closed(0.0, 20.0));
  }
};

/// A rotor that loses part of its thrust (a chipped propeller, a failing motor) from start_s on.
struct RotorFault {
  int rotor = 1;               ///< 1 to the robot's rotor count (the robot file's numbering)
  double start_s = 0.0;
  double thrust_scale = 0.7;   ///< thrust and reaction torque made, as a fraction of nominal
  /// A failure detector (PX4's, from ESC telemetry) tells the flight stack this long after start_s,
  /// and the allocation then scales the rotor's column by thrust_scale; null: never told (the
  /// observers alone see the loss as a disturbance).
  std::optional<double> detection_lag_s;
  template <class V> void fields(V& v) {
    v.field("rotor", rotor, 1, kMaxRotors);
    v.field("start_s", start_s, Range::nonNegative());
    v.field("thrust_scale", thrust_scale, Range::closed(0.0, 1.0));
    v.field("detection_lag_s", detection_lag_s, Range::nonNegative());
  }
};

struct DisturbanceConfig {
  std::vector<TorqueStep> torque_steps;
  std::vector<TorqueSine> torque_sines;
  WindConfig wind;
  std::vector<RotorFault> rotor_faults;
  template <class V> void fields(V& v) {
    v.list("torque_steps", torque_steps);
    v.list("torque_sines", torque_sines);
    v.section("wind", wind);
    v.list("rotor_faults", rotor_faults);
  }
};

/// Pass/fail limits evaluated on the summary; an unset key is not checked.
struct ChecksConfig {
  std::optional<ExitStatus> exit_status;  ///< how the run is expected to end (any but running)
  std::optional<bool> cut_success;
  std::optional<double> max_abs_roll_deg, max_abs_pitch_deg, max_abs_yaw_error_deg;
  std::optional<double> max_rms_roll_error_deg, max_rms_pitch_error_deg, max_rms_yaw_error_deg;
  std::optional<double> max_cut_duration_s;
  std::optional<cutting::CutFailure> cut_failure;  ///< the failure a cut is expected to end with (or none)
  std::optional<double> max_cutting_abs_roll_deg, max_cutting_abs_pitch_deg;  ///< over the cut phase
  std::optional<double> max_eso_rms_error_radps2;  ///< ESO estimate against the truth, worst axis
  // pruning jobs (summary.job)
  std::optional<bool> all_targets_cut;        ///< every target cut (expected value)
  std::optional<double> min_line_distance_m;  ///< the robot never came closer to the line than this
  std::optional<bool> pieces_clear_of_line;   ///< no falling piece entered the line's clearance (expected value)
  std::optional<bool> robot_clear_of_tree;    ///< the airframe never touched the tree (expected value)
  std::optional<double> max_job_time_s, max_energy_Wh;
  // clearing a corridor (summary.corridor)
  std::optional<bool> corridor_clear;  ///< no branch left inside corridor.clearance_m at the end (expected value)
  template <class V> void fields(V& v) {
    v.choice("exit_status", exit_status, kExitStatusNames);
    v.field("cut_success", cut_success);
    v.choice("cut_failure", cut_failure, cutting::kCutFailureNames);
    v.field("max_cutting_abs_roll_deg", max_cutting_abs_roll_deg, Range::nonNegative());
    v.field("max_cutting_abs_pitch_deg", max_cutting_abs_pitch_deg, Range::nonNegative());
    v.field("max_eso_rms_error_radps2", max_eso_rms_error_radps2, Range::nonNegative());
    v.field("max_abs_roll_deg", max_abs_roll_deg, Range::nonNegative());
    v.field("max_abs_pitch_deg", max_abs_pitch_deg, Range::nonNegative());
    v.field("max_abs_yaw_error_deg", max_abs_yaw_error_deg, Range::nonNegative());
    v.field("max_rms_roll_error_deg", max_rms_roll_error_deg, Range::nonNegative());
    v.field("max_rms_pitch_error_deg", max_rms_pitch_error_deg, Range::nonNegative());
    v.field("max_rms_yaw_error_deg", max_rms_yaw_error_deg, Range::nonNegative());
    v.field("max_cut_duration_s", max_cut_duration_s, Range::positive());
    v.field("all_targets_cut", all_targets_cut);
    v.field("min_line_distance_m", min_line_distance_m, Range::nonNegative());
    v.field("pieces_clear_of_line", pieces_clear_of_line);
    v.field("robot_clear_of_tree", robot_clear_of_tree);
    v.field("max_job_time_s", max_job_time_s, Range::positive());
    v.field("max_energy_Wh", max_energy_Wh, Range::positive());
    v.field("corridor_clear", corridor_clear);
  }
};

struct OutputConfig {
  double telemetry_rate_hz = 100.0;  ///< 0: one row per control tick
  /// Frames of poses.bin per second (sim/poses.h): every physics/rate ticks, rounded. 50 Hz: the
  /// motion of a cut (the blade feeds at cm/s, a falling piece moves 2 cm a frame at 1 m/s) reads
  /// smoothly with the page's interpolation, at about 30 bytes per body and frame.
  double poses_rate_hz = 50.0;
  template <class V> void fields(V& v) {
    v.field("telemetry_rate_hz", telemetry_rate_hz, Range::nonNegative());
    v.field("poses_rate_hz", poses_rate_hz, Range::closed(1.0, 10000.0));
  }
};

struct Scenario {
  std::string name = "unnamed";
  std::string description;
  double duration_s = 10.0;
  std::uint64_t seed = 1;
  RobotConfig robot;
  PlantConfig plant;
  PhysicsConfig physics;
  ControllerConfig controller;
  SensorsConfig sensors;
  ContactDetectionConfig contact_detection;
  control::AllocationSwitching allocation_switching = control::AllocationSwitching::Step;  ///< step | blend | off
  double allocation_blend_s = 0.3;            ///< ramp time of the blended switch
  BranchConfig branch;
  TreeConfig tree;            ///< pruning jobs
  PowerLineConfig power_line;  ///< pruning jobs
  CorridorConfig corridor;     ///< clearing a corridor
  CuttingConfig cutting;
  MissionConfig mission;
  InitialConfig initial;
  ReferenceConfig reference;
  DisturbanceConfig disturbance;
  ChecksConfig checks;
  OutputConfig output;
  template <class V> void fields(V& v) {
    v.field("name", name);
    v.field("description", description);
    v.field("duration_s", duration_s, {0.0, 3600.0, true});
    v.field("seed", seed);
    v.section("robot", robot);
    v.section("plant", plant);
    v.section("physics", physics);
    v.section("controller", controller);
    v.section("sensors", sensors);
    v.section("contact_detection", contact_detection);
    v.choice("allocation_switching", allocation_switching, control::kAllocationSwitchingNames);
    v.field("allocation_blend_s", allocation_blend_s, Range::closed(0.0, 5.0));
    v.section("branch", branch);
    v.section("tree", tree);
    v.section("power_line", power_line);
    v.section("corridor", corridor);
    v.section("cutting", cutting);
    v.section("mission", mission);
    v.section("initial", initial);
    v.section("reference", reference);
    v.section("disturbance", disturbance);
    v.section("checks", checks);
    v.section("output", output);
  }
};

}  // namespace skyprune::sim
