#include "sim/simulation.h"

#include "control/allocation.h"
#include "control/math_util.h"
#include "control/position_loop.h"
#include "physics/actuators.h"
#include "physics/aerodynamics.h"
#include "physics/frames.h"
#include "physics/sensors.h"
#include "physics/world.h"
#include "sim/attitude_stack.h"
#include "sim/config_io.h"
#include "sim/cut_mission.h"
#include "sim/cut_scene.h"
#include "sim/reference.h"
#include "sim/robot_geometry.h"
#include "sim/summary.h"
#include "sim/video_recorder.h"
#include "physics/mesh_loader.h"

#include <array>
#include <atomic>
#include <chrono>
#include <optional>
#include <unistd.h>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace skyprune::sim {

void writeFileAtomic(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot open for writing");
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(tmp.string() + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
/// Body rate beyond which the state is treated as numerically gone (rad/s).
constexpr double kDivergedRate_radps = 60.0;
/// Tilt beyond which the airframe cannot recover (80 deg): the run ends as crashed.
const double kCosCrashTilt = std::cos(80.0 * M_PI / 180.0);

physics::RotorBankParams rotorParams(const RobotConfig& r) {
  physics::RotorBankParams p;
  p.arm_length_m = r.rotors.arm_length_m;
  p.k_f = r.rotors.k_f;
  p.k_m = r.rotors.k_m;
  p.omega_min_radps = r.rotors.omega_min_radps;
  p.omega_max_radps = r.rotors.omega_max_radps;
  p.time_constant_s = r.rotors.time_constant_s;
  p.rotor_inertia_kgm2 = r.rotors.inertia_kgm2;
  return p;
}

/// Torque each axis can get at hover without touching the rotor limits: roll/pitch move all four
/// rotors by +-dF (4 a dF), yaw by the rotor yaw authority.
Eigen::Vector3d torqueAuthority(const RobotConfig& r, double gravity_mps2) {
  const control::RotorGeometry g = rotorGeometry(r);
  const double f_hover_N = r.mass_kg * gravity_mps2;
  const double F_bar = f_hover_N / 4.0;
  const double F_max = g.k_f * g.omega_max_radps * g.omega_max_radps;
  const double F_min = g.k_f * g.omega_min_radps * g.omega_min_radps;
  const double dF = std::min(F_max - F_bar, F_bar - F_min);
  const double a = g.halfSpan_m();
  return {4.0 * a * dF, 4.0 * a * dF, control::rotorYawAuthority_Nm(g, f_hover_N)};
}

struct PathTarget {
  Eigen::Vector3d p_W_m, v_W_mps;
  bool moving = false;
};

PathTarget pathTarget(const MissionConfig& m, double t_s) {
  PathTarget out{m.hover_point_m, Eigen::Vector3d::Zero(), false};
  if (m.type != "path" || t_s < m.path_start_s) return out;
  const Eigen::Vector3d d = m.path_end_m - m.hover_point_m;
  const double length_m = d.norm();
  if (length_m <= 0.0) return out;
  const double s_m = (t_s - m.path_start_s) * m.path_speed_mps;
  if (s_m >= length_m) {
    out.p_W_m = m.path_end_m;
    return out;
  }
  out.p_W_m = m.hover_point_m + d * (s_m / length_m);
  out.v_W_mps = d / length_m * m.path_speed_mps;
  out.moving = true;
  return out;
}

struct StatsAccumulator {
  double max_roll = 0, max_pitch = 0, max_yaw_err = 0;
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  long n = 0;
  void add(const Eigen::Vector3d& euler, const Eigen::Vector3d& ref) {
    Eigen::Vector3d e = euler - ref;
    e[2] = control::wrapAngle(e[2]);
    max_roll = std::max(max_roll, std::abs(euler[0]));
    max_pitch = std::max(max_pitch, std::abs(euler[1]));
    max_yaw_err = std::max(max_yaw_err, std::abs(e[2]));
    sum_sq += e.cwiseAbs2();
    ++n;
  }
  AttitudeStats stats() const {
    AttitudeStats s;
    s.max_abs_roll_deg = max_roll * kRadToDeg;
    s.max_abs_pitch_deg = max_pitch * kRadToDeg;
    s.max_abs_yaw_error_deg = max_yaw_err * kRadToDeg;
    if (n > 0) {
      const Eigen::Vector3d rms = (sum_sq / static_cast<double>(n)).cwiseSqrt() * kRadToDeg;
      s.rms_roll_error_deg = rms[0];
      s.rms_pitch_error_deg = rms[1];
      s.rms_yaw_error_deg = rms[2];
    }
    s.samples = n;
    return s;
  }
};

bool finite(const physics::BodyState& s) {
  return s.p_WB_m.allFinite() && s.v_WB_W_mps.allFinite() && s.q_WB.coeffs().allFinite() && s.w_WB_B_radps.allFinite();
}

}  // namespace

RunResult runScenario(const Scenario& sc, const RunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  RunResult result;

  const double physics_rate_hz = sc.physics.rate_hz;
  const double dt_s = 1.0 / physics_rate_hz;
  const auto control_div = static_cast<std::int64_t>(std::llround(physics_rate_hz / sc.controller.rate_hz));
  const double control_dt_s = dt_s * static_cast<double>(control_div);
  const auto outer_div =
      std::max<std::int64_t>(1, std::llround(sc.controller.rate_hz / sc.controller.position.rate_hz));
  const double outer_dt_s = control_dt_s * static_cast<double>(outer_div);
  const std::int64_t telemetry_div =
      sc.output.telemetry_rate_hz <= 0.0
          ? 1
          : std::max<std::int64_t>(1, std::llround(sc.controller.rate_hz / sc.output.telemetry_rate_hz));
  const auto total_ticks = static_cast<std::int64_t>(std::llround(sc.duration_s * physics_rate_hz));

  // ---- the plant (truth may differ from the robot file the controllers know)
  const double mass_true_kg = sc.robot.mass_kg * sc.plant.mass_scale;
  const Eigen::Vector3d inertia_true_kgm2 = sc.robot.inertia_kgm2 * sc.plant.inertia_scale;
  physics::BodyState initial;
  initial.p_WB_m = sc.initial.position_m;
  initial.q_WB = quaternionFromEulerZyx({0.0, 0.0, sc.initial.yaw_rad});
  if (sc.initial.on_ground) {
    // Rest on the skids: the lowest point of the mesh just above the ground plane.
    initial.p_WB_m.z() = -physics::meshBounds(physics::loadMeshFile(sc.robot.mesh)).first.z() + physics::kHullMargin_m;
  }
  const bool cut_mission = sc.mission.type == "cut";
  if (cut_mission) initial.p_WB_m = cutGeometry(sc).standoff_p_W_m;  // the mission starts at the stand-off
  physics::World world_storage({physics_rate_hz, sc.physics.gravity_mps2});
  physics::World* w = &world_storage;
  w->addAirframe({mass_true_kg, inertia_true_kgm2, sc.robot.mesh}, initial);

  // ---- the cut scene: tree, branch, saw and the cutting engine
  std::filesystem::path temp_mesh_dir;
  std::optional<CutScene> scene;
  std::optional<CutMission> cut_plan;
  if (cut_mission) {
    std::filesystem::path mesh_dir = options.out_dir / "meshes";
    if (options.out_dir.empty()) {
      static std::atomic<unsigned> counter{0};
      temp_mesh_dir = std::filesystem::temp_directory_path() /
                      ("skyprune-meshes-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
      mesh_dir = temp_mesh_dir;
    }
    scene.emplace(buildCutScene(*w, sc, mesh_dir));
    cut_plan.emplace(sc, scene->geometry, scene->engine->params().motor.noLoadSpeed_radps());
  }

  physics::RotorBank rotors(rotorParams(sc.robot));
  physics::DuctPair ducts({sc.robot.ducts.half_spacing_m, sc.robot.ducts.max_thrust_N, sc.robot.ducts.time_constant_s,
                           sc.robot.ducts.height_m});
  physics::DragParams drag{sc.robot.drag.linear_Nspm, sc.robot.drag.quadratic_Ns2pm2, sc.robot.drag.angular_Nmspr};
  physics::WindField wind{sc.disturbance.wind.velocity_mps, sc.disturbance.wind.gust_amplitude_mps,
                          sc.disturbance.wind.gust_frequency_hz};
  const bool has_wind = !sc.disturbance.wind.velocity_mps.isZero() || !sc.disturbance.wind.gust_amplitude_mps.isZero();
  const double omega_hover_radps = std::sqrt(mass_true_kg * sc.physics.gravity_mps2 / (4.0 * sc.robot.rotors.k_f));
  rotors.setSpeeds(Eigen::Vector4d::Constant(sc.initial.on_ground ? sc.robot.rotors.omega_min_radps : omega_hover_radps));

  // Each random source has its own stream derived from the scenario seed.
  physics::Gyro gyro({sc.sensors.gyro.rate_hz, sc.sensors.gyro.noise_std_radps, sc.sensors.gyro.bias_std_radps},
                     physics_rate_hz, sc.seed * 0x9E3779B97F4A7C15ull + 1);
  physics::AttitudeSensor attitude_sensor({sc.sensors.attitude.rate_hz, sc.sensors.attitude.noise_std_rad},
                                          physics_rate_hz, sc.seed * 0x9E3779B97F4A7C15ull + 2);
  physics::PositionSensor position_sensor({sc.sensors.position.rate_hz, sc.sensors.position.noise_std_m,
                                           sc.sensors.position.velocity_noise_std_mps},
                                          physics_rate_hz, sc.seed * 0x9E3779B97F4A7C15ull + 3);

  // ---- the flight stack (nominal parameters only)
  const Eigen::Vector3d authority_Nm = torqueAuthority(sc.robot, sc.physics.gravity_mps2);
  AttitudeStack attitude(sc.controller, sc.robot.inertia_kgm2, authority_Nm);
  control::PositionLoopConfig plc;
  plc.mass_kg = sc.robot.mass_kg;
  plc.gravity_mps2 = sc.physics.gravity_mps2;
  plc.pos_p = sc.controller.position.pos_p;
  plc.vel_p = sc.controller.position.vel_p;
  plc.vel_i = sc.controller.position.vel_i;
  plc.max_speed_xy_mps = sc.controller.position.max_speed_xy_mps;
  plc.max_speed_z_mps = sc.controller.position.max_speed_z_mps;
  plc.max_tilt_rad = sc.controller.position.max_tilt_deg * M_PI / 180.0;
  control::PositionLoop position_loop(plc);
  const control::Allocator allocator(rotorGeometry(sc.robot), ductGeometry(sc.robot));

  std::unique_ptr<TelemetryWriter> telemetry;
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    writeFileAtomic(options.out_dir / "scenario.yaml", emitScenario(sc));
    telemetry = std::make_unique<TelemetryWriter>(options.out_dir / "telemetry.csv");
  }

  // ---- video: frames at whole multiples of the physics tick, sim time as video time
  std::unique_ptr<render::FrameSink> video;
  std::int64_t frame_div = 0;
  std::vector<std::string> airframe_parts;
  std::vector<std::pair<double, double>> eso_history;
  // Rotor angles about +z_B (integrated from the simulated speeds, for the video) and where the hubs are.
  std::array<double, 4> rotor_angle_rad{};
  std::array<Eigen::Vector3d, 4> propeller_hub_B_m = physics::rotorPositions_B(sc.robot.rotors.arm_length_m);
  if (options.video) {
    frame_div = std::max<std::int64_t>(1, std::llround(physics_rate_hz / options.video->fps));
    video = openVideo(*options.video, physics_rate_hz / static_cast<double>(frame_div));
    result.render_device = video->device();
    for (const physics::MeshPart& part : physics::loadMeshFile(sc.robot.mesh)) {
      airframe_parts.push_back(part.name);
      // A propeller turns about the centre of the airframe's disc part of its rotor ("rotor1".."rotor4").
      for (int i = 0; i < 4; ++i) {
        if (part.name != "rotor" + std::to_string(i + 1) || part.vertices_m.empty()) continue;
        const auto [lo, hi] = physics::partBounds(part);
        propeller_hub_B_m[static_cast<std::size_t>(i)] = 0.5 * (lo + hi);
      }
    }
  }

  // Carried between control ticks.
  Eigen::Vector4d rotor_cmd_radps = rotors.speeds_radps();
  double duct_left_cmd_N = 0.0, duct_right_cmd_N = 0.0;
  Eigen::Vector3d applied_torque_Nm = Eigen::Vector3d::Zero();
  Eigen::Vector3d unallocated_torque_Nm = Eigen::Vector3d::Zero();
  Eigen::Vector3d actuator_torque_Nm = Eigen::Vector3d::Zero();
  double actuator_thrust_N = 0.0;
  const double lag_alpha = sc.controller.eso.actuator_lag_model
                               ? 1.0 - std::exp(-control_dt_s / sc.robot.rotors.time_constant_s)
                               : 1.0;
  const double gyro_alpha = sc.controller.gyro_cutoff_hz > 0.0
                                ? 1.0 - std::exp(-2.0 * M_PI * sc.controller.gyro_cutoff_hz * control_dt_s)
                                : 1.0;
  Eigen::Vector3d gyro_filtered_B = Eigen::Vector3d::Zero();
  const double tilt_alpha = sc.controller.position.attitude_ref_cutoff_hz > 0.0
                                ? 1.0 - std::exp(-2.0 * M_PI * sc.controller.position.attitude_ref_cutoff_hz * control_dt_s)
                                : 1.0;
  Eigen::Vector2d tilt_ref_rad = Eigen::Vector2d::Zero();
  bool tilt_ref_initialised = false;
  Eigen::Vector3d w_prev_B_radps = w->airframeState().w_WB_B_radps;
  Eigen::Vector3d w_dot_B_radps2 = Eigen::Vector3d::Zero();
  StatsAccumulator stats;
  StatsAccumulator cutting_stats;  // over the cut phase
  // The contact sensor: the true contact, delayed by lag_s (a ring of one flag per physics tick).
  const auto lag_ticks = static_cast<std::size_t>(std::llround(sc.contact_detection.lag_s * physics_rate_hz));
  std::vector<char> contact_ring(lag_ticks + 1, 0);
  bool contact_sensed = false;
  // Allocation switching to moments about the contact (model.md section 7), for the ESO-NFTSM stack.
  const Eigen::Vector3d inertia_nominal = sc.robot.inertia_kgm2;
  const Eigen::Vector3d inertia_pivot =
      control::inertiaAboutPoint(inertia_nominal.asDiagonal(), sc.robot.mass_kg, -sc.robot.contact_point_m).diagonal();
  const bool switching = cut_mission && sc.allocation_switching != "off" && attitude.usesObserver();
  double contact_weight = 0.0;
  control::PositionLoop::Output pout{};
  Eigen::Vector3d eso_err_sq = Eigen::Vector3d::Zero();
  long eso_samples = 0;
  double pos_err_sq = 0.0;
  long pos_samples = 0;
  double collective_sum_N = 0.0;
  double thrust_sum_N = 0.0;
  long collective_samples = 0;
  bool airborne = !sc.initial.on_ground;
  bool maybe_landed = sc.initial.on_ground;
  bool initialised = false;
  std::int64_t progress_every = std::max<std::int64_t>(1, total_ticks / 100);
  TelemetryRow row;
  std::int64_t tick = 0;
  std::int64_t control_tick = 0;

  physics::BodyState truth = w->airframeState();
  for (; tick < total_ticks; ++tick) {
    const double t_s = static_cast<double>(tick) * dt_s;
    const Eigen::Vector3d tau_dist_B = disturbanceTorque_B(sc.disturbance, t_s);

    // ---- sensors (sampled on their own schedules; held between samples)
    gyro.observe(tick, truth.w_WB_B_radps);
    attitude_sensor.observe(tick, truth.q_WB);
    position_sensor.observe(tick, truth);

    if (tick % control_div == 0) {
      const Eigen::Vector3d& gyro_B = gyro.read();
      const Eigen::Quaterniond& q_meas = attitude_sensor.read();
      const physics::PositionSensor::Reading& pos_meas = position_sensor.read();
      // Gyro low-pass at the control rate (PX4 filters its gyro the same way before the rate loop).
      gyro_filtered_B = initialised ? gyro_filtered_B + gyro_alpha * (gyro_B - gyro_filtered_B) : gyro_B;
      const Eigen::Vector3d euler_meas = eulerZyxFromQuaternion(q_meas);
      AttitudeReadings readings{q_meas, euler_meas, gyro_filtered_B, eulerZyxRates(euler_meas, gyro_filtered_B)};
      // Landed logic (as PX4's land detector): until the position reading shows the robot 10 cm
      // off its start, ground contact torques are not a disturbance to learn, so the observers
      // and integrators restart from the readings every tick.
      if (maybe_landed && pos_meas.p_WB_m.z() > sc.initial.position_m.z() + 0.1) maybe_landed = false;
      if (!initialised || maybe_landed) {
        attitude.reset(readings);
        initialised = true;
      }
      // ---- mission: what to fly
      PathTarget path = pathTarget(sc.mission, t_s);
      std::optional<CutMission::Output> plan;
      if (cut_plan) {
        const cutting::CutStatus& cs = scene->engine->status();
        plan = cut_plan->update({t_s, pos_meas.p_WB_m, pos_meas.v_WB_W_mps, cs.blade_speed_radps, contact_sensed,
                                 !cs.separation.empty(), cs.failure != cutting::CutFailure::None},
                                control_dt_s);
        path.p_W_m = plan->p_ref_W_m;
        path.v_W_mps = plan->v_ref_W_mps;
        path.moving = plan->hold_pitch_level;
        scene->engine->setMotorEnabled(plan->saw_on);
        if (result.phases.empty() || result.phases.back().first != CutMission::name(plan->phase)) {
          result.phases.emplace_back(CutMission::name(plan->phase), t_s);
        }
        if (plan->missed) scene->engine->markMissed(t_s);
      }
      const bool tracking = sc.mission.type == "tracking";
      const AxisTarget yaw_ref = evaluateReference(sc.reference.yaw, t_s);
      control::PositionLoop::Input pin{};
      pin.p_W_m = pos_meas.p_WB_m;
      pin.v_W_mps = pos_meas.v_WB_W_mps;
      pin.p_ref_W_m = path.p_W_m;
      pin.v_ref_W_mps = path.v_W_mps;
      // The ducts' feed thrust is a known force: cancel it by feed-forward rather than integrator
      // (in a cut the feed is the point: it pushes the blade through the wood).
      pin.a_ref_W_mps2 = -(q_meas * Eigen::Vector3d(cut_mission ? 0.0 : sc.mission.duct_feed_N, 0.0, 0.0)) / sc.robot.mass_kg;
      pin.a_ref_W_mps2.z() = 0.0;
      pin.yaw_ref_rad = yaw_ref.angle_rad + sc.initial.yaw_rad;
      pin.roll_rad = readings.euler_rad[0];
      pin.pitch_rad = readings.euler_rad[1];
      pin.hold_xy = !tracking;
      // The outer loop runs at its own (slower) rate; its output is held in between.
      if (control_tick % outer_div == 0) pout = position_loop.update(pin, outer_dt_s);

      AttitudeTargets targets;
      if (tracking) {
        const AxisTarget r = evaluateReference(sc.reference.roll, t_s);
        const AxisTarget p = evaluateReference(sc.reference.pitch, t_s);
        targets.angle_rad = {r.angle_rad, p.angle_rad, pin.yaw_ref_rad};
        targets.rate_radps = {r.rate_radps, p.rate_radps, yaw_ref.rate_radps};
        targets.accel_radps2 = {r.accel_radps2, p.accel_radps2, yaw_ref.accel_radps2};
      } else {
        // The position loop's tilt follows noisy position/velocity readings: smooth it before the
        // high-gain attitude law sees it.
        tilt_ref_rad = tilt_ref_initialised ? tilt_ref_rad + tilt_alpha * (Eigen::Vector2d(pout.roll_ref_rad, pout.pitch_ref_rad) - tilt_ref_rad)
                                            : Eigen::Vector2d(pout.roll_ref_rad, pout.pitch_ref_rad);
        tilt_ref_initialised = true;
        if (plan && plan->hold_pitch_level) tilt_ref_rad[1] = 0.0;  // the ducts push; the blade stays level
        targets.angle_rad = {tilt_ref_rad[0], tilt_ref_rad[1], pin.yaw_ref_rad};
        targets.rate_radps = {0.0, 0.0, yaw_ref.rate_radps};
        targets.accel_radps2 = {0.0, 0.0, yaw_ref.accel_radps2};
      }

      // ---- allocation frame: CoM, or the contact point once the sensor reports contact
      if (switching) {
        const double target = contact_sensed ? 1.0 : 0.0;
        double next = target;
        // The blended switch ramps in over allocation_blend_s as the kerf forms; it drops out at
        // once, since a separation frees the airframe in one step and keeping the pivot's model
        // (pitch gain x6.7) on a free airframe is what shakes it.
        if (sc.allocation_switching == "blend" && sc.allocation_blend_s > 0.0 && target > contact_weight) {
          next = std::min(target, contact_weight + control_dt_s / sc.allocation_blend_s);
        }
        if (next != contact_weight) {
          const Eigen::Vector3d inertia = (1.0 - next) * inertia_nominal + next * inertia_pivot;
          // Same rotor output in the new frame: U_theta about the blended point = U_theta,CoM + lambda x_T f.
          const Eigen::Vector3d offset(0.0, (next - contact_weight) * sc.robot.contact_point_m.x() * pout.collective_N, 0.0);
          attitude.switchModel(inertia, offset);
          applied_torque_Nm += offset;
          contact_weight = next;
        }
        attitude.setTorqueCentre(Eigen::Vector3d(0.0, contact_weight * sc.robot.contact_point_m.x() * pout.collective_N, 0.0));
      }

      // ---- attitude control and allocation
      const AttitudeCommand cmd = attitude.update(readings, targets, applied_torque_Nm, unallocated_torque_Nm, control_dt_s);
      control::AllocatorInput ain{};
      ain.collective_N = pout.collective_N;
      ain.torque_Nm = cmd.torque_B_Nm;
      ain.feed_N = plan ? plan->duct_feed_N : sc.mission.duct_feed_N;
      ain.contact_weight = contact_weight;
      ain.x_T_m = sc.robot.contact_point_m.x();
      const control::AllocatorOutput aout = allocator.update(ain);
      rotor_cmd_radps = aout.rotor_omega_radps;
      duct_left_cmd_N = aout.duct_left_N;
      duct_right_cmd_N = aout.duct_right_N;

      // The true lumped disturbance in the ESO's units: F = theta_dd - b0 u, with theta_dd the true
      // angular acceleration over the last physics step (small-angle: Euler rates ~ body rates) and
      // u the control torque the actuators really produced in it (motor lag included). Everything
      // else (external torques, inertia error, gyroscopic and drag torques) is in F.
      // In the contact frame the law's torque includes lambda x_T f: the truth uses the same frame.
      Eigen::Vector3d actuator_torque_frame_Nm = actuator_torque_Nm;
      actuator_torque_frame_Nm.y() += contact_weight * sc.robot.contact_point_m.x() * actuator_thrust_N;
      const Eigen::Vector3d dist_true = w_dot_B_radps2 - attitude.b0().cwiseProduct(actuator_torque_frame_Nm);
      // What the controller believes it applies: the allocator's achieved torque passed through
      // the nominal motor lag of the robot file (a model the controller owns, not the truth).
      applied_torque_Nm += lag_alpha * (aout.achieved_torque_Nm - applied_torque_Nm);
      unallocated_torque_Nm = aout.unallocated_torque_Nm;

      // ---- bookkeeping on truth
      const Eigen::Vector3d euler_true = eulerZyxFromQuaternion(truth.q_WB);
      stats.add(euler_true, targets.angle_rad);
      if (plan && plan->phase == CutMission::Phase::Cut) cutting_stats.add(euler_true, targets.angle_rad);
      if (control_tick > 0) {
        eso_err_sq += (cmd.eso_disturbance_radps2 - dist_true).cwiseAbs2();
        ++eso_samples;
      }
      if (!tracking) {
        pos_err_sq += (truth.p_WB_m - path.p_W_m).squaredNorm();
        ++pos_samples;
      }
      if (t_s >= sc.duration_s - 1.0) {
        collective_sum_N += pout.collective_N;
        thrust_sum_N += sc.robot.rotors.k_f * rotors.speeds_radps().squaredNorm();
        ++collective_samples;
      }
      result.final_position_error_m = (truth.p_WB_m - path.p_W_m).norm();

      const bool write_row = telemetry && control_tick % telemetry_div == 0;
      if (write_row || options.on_sample || video) {
      row.t_s = t_s;
      if (plan) {
        row.phase = CutMission::name(plan->phase);
      } else if (tracking) {
        row.phase = "tracking";
      } else if (!airborne) {
        row.phase = "takeoff";
      } else if (sc.initial.on_ground && truth.p_WB_m.z() < path.p_W_m.z() - 0.2 && !path.moving) {
        row.phase = "takeoff";
      } else {
        row.phase = path.moving ? "path" : "hover";
      }
      row.euler_rad = euler_true;
      row.euler_ref_rad = targets.angle_rad;
      row.w_B_radps = truth.w_WB_B_radps;
      row.p_W_m = truth.p_WB_m;
      row.v_W_mps = truth.v_WB_W_mps;
      row.rotor_radps = rotors.speeds_radps();
      row.duct_left_N = ducts.left_N();
      row.duct_right_N = ducts.right_N();
      row.torque_cmd_Nm = cmd.torque_B_Nm;
      row.eso_dist = cmd.eso_disturbance_radps2;
      row.dist_true = dist_true;
      row.collective_N = pout.collective_N;
      row.disturbance_torque_x_Nm = tau_dist_B.x();
      row.disturbance_torque_y_Nm = tau_dist_B.y();
      row.disturbance_torque_z_Nm = tau_dist_B.z();
      row.gamma = aout.gamma;
      row.allocation_mode = contact_weight <= 0.0 ? "free" : contact_weight >= 1.0 ? "contact" : "blend";
      if (scene) {
        const cutting::CutStatus& cs = scene->engine->status();
        row.saw_contact = cs.contact ? 1 : 0;
        row.cut_depth_m = cs.depth_m;
        row.cutting_force_N = cs.main_force_N;
        row.feed_force_N = cs.feed_force_N;
        row.blade_speed_radps = cs.blade_speed_radps;
        row.saw_state = cs.saw_state;
        row.contact_sensed = contact_sensed ? 1 : 0;
        row.blade_tilt_rad = cs.tilt_rad;
        row.motor_current_A = cs.motor_current_A;
      }
      row.saturated = aout.saturated ? 1 : 0;
      if (options.on_sample) options.on_sample(row);
      if (write_row) telemetry->write(row);
      }
      ++control_tick;
    }

    // ---- a video frame of the state at this tick
    if (video && tick % frame_div == 0) {
      eso_history.emplace_back(row.eso_dist[1], row.dist_true[1]);
      if (eso_history.size() > 240) eso_history.erase(eso_history.begin());
      render::Snapshot snap;
      snap.t_s = t_s;
      Eigen::Isometry3d T_WB = Eigen::Isometry3d::Identity();
      T_WB.linear() = truth.q_WB.toRotationMatrix();
      T_WB.translation() = truth.p_WB_m;
      const bool propellers = !sc.robot.propeller_mesh.empty();
      for (const std::string& part : airframe_parts) {
        Eigen::Vector3f rgb(0.78f, 0.76f, 0.72f);  // airframe grey
        if (part.rfind("rotor", 0) == 0) {
          if (propellers) continue;  // the propeller file brings its own blur disc
          rgb = {0.15f, 0.15f, 0.17f};
        }
        if (part.rfind("duct", 0) == 0) rgb = {0.20f, 0.35f, 0.65f};
        if (part == "cutter_arm" || part == "saw_motor") rgb = {0.85f, 0.45f, 0.10f};
        if (part.rfind("leg", 0) == 0 || part.rfind("skid", 0) == 0) rgb = {0.25f, 0.25f, 0.25f};
        snap.objects.push_back({sc.robot.mesh, part, T_WB, rgb});
      }
      if (propellers) {
        // Each propeller at its rotor's simulated angle: at 30 frames per second a rotor turning
        // ~400 rad/s moves ~13 rad a frame, so it strobes as it would on a real camera.
        for (std::size_t i = 0; i < 4; ++i) {
          Eigen::Isometry3d T_BR = Eigen::Isometry3d::Identity();
          T_BR.translation() = propeller_hub_B_m[i];
          T_BR.linear() = Eigen::AngleAxisd(rotor_angle_rad[i], Eigen::Vector3d::UnitZ()).toRotationMatrix();
          snap.objects.push_back({sc.robot.propeller_mesh, "propeller", T_WB * T_BR, {0.10f, 0.10f, 0.11f}});
          // The disc the spinning propeller sweeps, as a camera blurs it.
          snap.objects.push_back({sc.robot.propeller_mesh, "blur_disc", T_WB * T_BR, {0.15f, 0.15f, 0.17f}, 0.22f});
        }
      }
      if (scene) {
        const Eigen::Isometry3d T_W_blade = scene->saw->pose_W();  // the hinge's angle: Bullet integrates the spin
        snap.objects.push_back({sc.robot.saw.blade_mesh, "", T_W_blade, {0.85f, 0.85f, 0.90f}});
        if (!sc.robot.saw.blade_marks_mesh.empty()) {
          snap.objects.push_back({sc.robot.saw.blade_marks_mesh, "teeth", T_W_blade, {0.30f, 0.30f, 0.32f}});
          snap.objects.push_back({sc.robot.saw.blade_marks_mesh, "stripe", T_W_blade, {0.90f, 0.55f, 0.05f}});
          snap.objects.push_back({sc.robot.saw.blade_marks_mesh, "nut", T_W_blade, {0.20f, 0.20f, 0.22f}});
        }
        snap.objects.push_back({scene->tree->staticMeshPath(), "", Eigen::Isometry3d::Identity(), {0.40f, 0.28f, 0.18f}, 1.0f, true});
        for (const physics::BranchPiece& piece : scene->tree->pieces()) {
          snap.objects.push_back({piece.mesh_path, "", piece.mesh_pose_W, {0.45f, 0.33f, 0.20f}});
        }
        snap.cut_point_W_m = scene->geometry.cut_point_W_m;
      } else {
        snap.cut_point_W_m = truth.p_WB_m + truth.q_WB * sc.robot.contact_point_m;
      }
      snap.focus_W_m = truth.p_WB_m;
      snap.robot_yaw_rad = eulerZyxFromQuaternion(truth.q_WB)[2];
      render::Overlay ov;
      ov.t_s = t_s;
      ov.phase = row.phase;
      ov.controller = sc.controller.type;
      ov.saw_state = row.saw_state;
      ov.allocation_mode = row.allocation_mode;
      ov.euler_rad = row.euler_rad;
      ov.euler_ref_rad = row.euler_ref_rad;
      ov.cut_depth_m = row.cut_depth_m;
      ov.cut_diameter_m = scene ? scene->engine->status().diameter_m : 0.0;
      ov.cutting_force_N = row.cutting_force_N;
      ov.blade_speed_radps = row.blade_speed_radps;
      ov.eso_history = eso_history;
      if (scene) {
        const cutting::CutStatus& cs = scene->engine->status();
        ov.checks_status = !cs.separation.empty() ? "cut: " + cs.separation
                           : cs.failure != cutting::CutFailure::None ? std::string("cut: FAIL ") + cutting::toString(cs.failure)
                                                                     : "cut: in progress";
      } else {
        ov.checks_status = "exit: " + result.exit_status;
      }
      if (options.on_frame) options.on_frame(snap);
      video->frame(snap, ov);
    }

    // ---- actuators and forces on the body
    if (!sc.disturbance.rotor_faults.empty()) {
      Eigen::Vector4d effectiveness = Eigen::Vector4d::Ones();
      for (const RotorFault& f : sc.disturbance.rotor_faults) {
        if (t_s >= f.start_s) effectiveness[f.rotor - 1] *= f.thrust_scale;
      }
      rotors.setEffectiveness(effectiveness);
    }
    rotors.step(rotor_cmd_radps, dt_s);
    if (video) {
      for (std::size_t i = 0; i < 4; ++i) {
        rotor_angle_rad[i] = std::remainder(rotor_angle_rad[i] + physics::kRotorSpin[i] * rotors.speeds_radps()[static_cast<Eigen::Index>(i)] * dt_s,
                                            2.0 * M_PI);
      }
    }
    ducts.step(duct_left_cmd_N, duct_right_cmd_N, dt_s);
    const physics::RotorWrench rw = rotors.wrench(truth.w_WB_B_radps);
    const physics::RotorWrench dw = ducts.wrench();
    const Eigen::Vector3d v_air_B = truth.q_WB.conjugate() * (truth.v_WB_W_mps - (has_wind ? wind.at(t_s) : Eigen::Vector3d::Zero()));
    const Eigen::Vector3d F_B = rw.force_B_N + dw.force_B_N + physics::dragForce_B(drag, v_air_B);
    const Eigen::Vector3d tau_B =
        rw.torque_B_Nm + dw.torque_B_Nm + physics::dragTorque_B(drag, truth.w_WB_B_radps) + tau_dist_B;
    actuator_torque_Nm = rw.torque_B_Nm - rw.gyroscopic_B_Nm + dw.torque_B_Nm;
    actuator_thrust_N = rw.force_B_N.z();
    w->applyAirframeWrench_B(F_B, tau_B, truth.q_WB);
    if (scene) scene->engine->beforeStep(t_s, dt_s);
    w->step();
    if (scene) {
      scene->engine->afterStep(t_s + dt_s);
      contact_ring[static_cast<std::size_t>(tick) % contact_ring.size()] = scene->engine->status().contact ? 1 : 0;
      // The oldest entry in the ring is the contact lag_s ago.
      contact_sensed = contact_ring[static_cast<std::size_t>(tick + 1) % contact_ring.size()] != 0;
    }

    // ---- after the step: derivatives for the true disturbance, exit conditions
    const physics::BodyState next = w->airframeState();
    w_dot_B_radps2 = (next.w_WB_B_radps - w_prev_B_radps) / dt_s;
    w_prev_B_radps = next.w_WB_B_radps;
    if (!finite(next) || next.w_WB_B_radps.norm() > kDivergedRate_radps || next.p_WB_m.norm() > 1e5) {
      result.exit_status = "diverged";
      result.exit_reason = "state left the numerical envelope (non-finite, |w| > 60 rad/s or |p| > 100 km)";
      ++tick;
      break;
    }
    // Tilt past the limit: the body z axis' vertical component below cos(limit).
    if ((next.q_WB * Eigen::Vector3d::UnitZ()).z() < kCosCrashTilt) {
      result.exit_status = "crashed";
      result.exit_reason = "tilt exceeded 80 deg";
      ++tick;
      break;
    }
    const bool touching = w->airframeTouchesGround();
    if (!airborne && !touching && next.p_WB_m.z() > w->airframeBottom_m() + 0.05) airborne = true;
    if (airborne && touching) {
      result.exit_status = "crashed";
      result.exit_reason = "hit the ground";
      ++tick;
      break;
    }
    truth = next;
    if (options.progress && tick % progress_every == 0) {
      options.progress(static_cast<double>(tick) / static_cast<double>(total_ticks));
    }
  }
  if (options.progress) options.progress(1.0);

  result.sim_time_s = static_cast<double>(tick) * dt_s;
  result.attitude = stats.stats();
  if (scene) {
    result.cut = scene->engine->status();
    result.cutting_attitude = cutting_stats.stats();
    for (const physics::BranchPiece& piece : scene->tree->pieces()) {
      if (piece.name == "free") result.free_piece_final_W_m = piece.p_W_m;
    }
  }
  scene.reset();
  if (!temp_mesh_dir.empty()) std::filesystem::remove_all(temp_mesh_dir);
  if (eso_samples > 0) result.eso_rms_error_radps2 = (eso_err_sq / static_cast<double>(eso_samples)).cwiseSqrt();
  if (pos_samples > 0) result.rms_position_error_m = std::sqrt(pos_err_sq / static_cast<double>(pos_samples));
  if (collective_samples > 0) {
    result.hover_collective_N = collective_sum_N / static_cast<double>(collective_samples);
    result.hover_thrust_N = thrust_sum_N / static_cast<double>(collective_samples);
  }
  if (telemetry) telemetry->close();
  if (video) {
    video->close();
    result.video_frames = video->frames();
  }

  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.real_time_factor = result.wall_time_s > 0.0 ? result.sim_time_s / result.wall_time_s : 0.0;
  result.summary = buildSummary(sc, result);
  result.checks_passed = result.summary["passed"].get<bool>();
  if (!options.out_dir.empty()) writeFileAtomic(options.out_dir / "summary.json", result.summary.dump(2) + "\n");
  return result;
}

}  // namespace skyprune::sim
