#include "sim/simulation.h"
#include "sim/run_watch.h"

#include "assets/mesh.h"
#include "assets/mesh_check.h"
#include "assets/procedural_mesh.h"
#include "common/denormals.h"

#include <btBulletDynamicsCommon.h>
#include "common/frames.h"
#include "sim/flight_setup.h"
#include "sim/plant.h"
#include "sim/reference.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <unistd.h>

namespace skyprune::sim {

namespace {

/// Body rate beyond which the state is treated as numerically gone (rad/s).
constexpr double kDivergedRate_radps = 60.0;
/// Tilt beyond which the airframe cannot recover (80 deg): the run ends as crashed.
const double kCosCrashTilt = std::cos(80.0 * M_PI / 180.0);

physics::BodyState initialState(const Scenario& sc, const std::optional<Eigen::Vector3d>& mission_start_W_m) {
  physics::BodyState initial;
  initial.p_WB_m = sc.initial.position_m;
  initial.q_WB = quaternionFromEulerZyx({0.0, 0.0, sc.initial.yaw_rad});
  if (sc.initial.on_ground) {
    // Rest on the skids: the lowest point of the mesh just above the ground plane.
    initial.p_WB_m.z() = -assets::meshBounds(assets::loadMeshFile(sc.robot.mesh)).first.z() + physics::kHullMargin_m;
  }
  if (mission_start_W_m) initial.p_WB_m = *mission_start_W_m;  // a cut starts at its stand-off, say
  return initial;
}

bool finite(const physics::BodyState& s) {
  return s.p_WB_m.allFinite() && s.v_WB_W_mps.allFinite() && s.q_WB.coeffs().allFinite() && s.w_WB_B_radps.allFinite();
}

/// Which quantity left the numerical envelope, and its value (the first found, in the order checked).
std::string divergedReason(const physics::BodyState& s) {
  const auto num = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", x);
    return std::string(buf);
  };
  std::string what;
  if (!s.p_WB_m.allFinite()) {
    what = "position not finite";
  } else if (!s.v_WB_W_mps.allFinite()) {
    what = "velocity not finite";
  } else if (!s.q_WB.coeffs().allFinite()) {
    what = "attitude not finite";
  } else if (!s.w_WB_B_radps.allFinite()) {
    what = "body rate not finite";
  } else if (s.w_WB_B_radps.norm() > kDivergedRate_radps) {
    what = "body rate |w| = " + num(s.w_WB_B_radps.norm()) + " rad/s > 60 rad/s";
  } else {
    what = "position |p| = " + num(s.p_WB_m.norm()) + " m > 100 km";
  }
  return "state left the numerical envelope: " + what;
}

/// The scenario's seed mixed per random source: each sensor has its own stream.
std::uint64_t streamSeed(const Scenario& sc, std::uint64_t stream) { return sc.seed * 0x9E3779B97F4A7C15ull + stream; }

/// A copy of the mesh at `path` scaled by `scale`, written into `dir` as `name`; its path.
std::string scaledMeshCopy(const std::string& path, double scale, const std::filesystem::path& dir, const char* name) {
  std::filesystem::create_directories(dir);
  const std::string out = (dir / name).string();
  const std::vector<assets::MeshPart> parts = assets::scaledMesh(assets::loadMeshFile(path), scale);
  assets::writeObj(out, parts, "skyprune mesh scaled by mesh_scale " + std::to_string(scale) + ": metres");
  return out;
}

/// Every mesh key of a scenario with its scale key and the name of its scaled copy (the two blade
/// meshes share one scale). Sc is Scenario or const Scenario.
template <class Sc>
auto meshSlots(Sc& sc) {
  struct Slot {
    decltype(&sc.robot.mesh) path;
    decltype(&sc.robot.mesh_scale) scale;
    std::string copy_name;
  };
  std::vector<Slot> slots{{&sc.robot.mesh, &sc.robot.mesh_scale, "airframe_scaled.obj"},
                          {&sc.robot.propeller_mesh, &sc.robot.propeller_mesh_scale, "propeller_scaled.obj"},
                          {&sc.branch.mesh, &sc.branch.mesh_scale, "branch_scaled.obj"}};
  for (std::size_t i = 0; i < sc.robot.saws.size(); ++i) {
    const std::string blade = i == 0 ? "blade" : "blade" + std::to_string(i);
    slots.push_back({&sc.robot.saws[i].blade_mesh, &sc.robot.saws[i].blade_mesh_scale, blade + "_scaled.obj"});
    slots.push_back({&sc.robot.saws[i].blade_marks_mesh, &sc.robot.saws[i].blade_mesh_scale, blade + "_marks_scaled.obj"});
  }
  for (std::size_t i = 0; i < sc.tree.branches.size(); ++i) {
    slots.push_back({&sc.tree.branches[i].mesh, &sc.tree.branches[i].mesh_scale,
                     "tree_branch" + std::to_string(i) + "_scaled.obj"});
  }
  return slots;
}

/// Whether the scenario names a mesh with a scale other than 1.
bool hasScaledMeshes(const Scenario& sc) {
  const auto slots = meshSlots(sc);
  return std::any_of(slots.begin(), slots.end(), [](const auto& m) { return !m.path->empty() && *m.scale != 1.0; });
}

/// The scenario as the plant builds it: a mesh with a mesh_scale other than 1 replaced by its scaled
/// copy in the mesh folder (the physics and the video read that copy).
Scenario withScaledMeshes(const Scenario& sc, const std::filesystem::path& mesh_dir) {
  Scenario out = sc;
  const auto slots = meshSlots(out);
  for (const auto& m : slots) {
    if (!m.path->empty() && *m.scale != 1.0) *m.path = scaledMeshCopy(*m.path, *m.scale, mesh_dir, m.copy_name.c_str());
  }
  for (const auto& m : slots) *m.scale = 1.0;  // after every copy: the blade's two meshes share theirs
  return out;
}

}  // namespace

Simulation::Plant::Plant(const Scenario& sc, const std::optional<Eigen::Vector3d>& mission_start_W_m)
    : world({sc.physics.rate_hz, sc.physics.gravity_mps2, sc.physics.solver_iterations}),
      rotors(sc.robot.rotors.rotors()),
      ducts(sc.robot.ducts),
      drag{sc.robot.drag.linear_Nspm, sc.robot.drag.quadratic_Ns2pm2, sc.robot.drag.angular_Nmspr},
      wind{sc.disturbance.wind.velocity_mps, sc.disturbance.wind.gust_amplitude_mps, sc.disturbance.wind.gust_frequency_hz},
      has_wind(!sc.disturbance.wind.velocity_mps.isZero() || !sc.disturbance.wind.gust_amplitude_mps.isZero()),
      gyro({sc.sensors.gyro.rate_hz, sc.sensors.gyro.noise_std_radps, sc.sensors.gyro.bias_std_radps}, sc.physics.rate_hz,
           streamSeed(sc, 1)),
      attitude_sensor({sc.sensors.attitude.rate_hz, sc.sensors.attitude.noise_std_rad}, sc.physics.rate_hz, streamSeed(sc, 2)),
      position_sensor({sc.sensors.position.rate_hz, sc.sensors.position.noise_std_m,
                       sc.sensors.position.velocity_noise_std_mps},
                      sc.physics.rate_hz, streamSeed(sc, 3)),
      accelerometer({sc.sensors.accelerometer.rate_hz, sc.sensors.accelerometer.noise_std_mps2,
                     sc.sensors.accelerometer.bias_std_mps2},
                    sc.physics.rate_hz, streamSeed(sc, 4)),
      contact_ring(static_cast<std::size_t>(std::llround(sc.contact_detection.lag_s * sc.physics.rate_hz)) + 1, 0) {
  // The plant: the truth may differ from the robot file the controllers know.
  world.addAirframe({sc.robot.mass_kg * sc.plant.mass_scale, sc.robot.inertia_kgm2 * sc.plant.inertia_scale, sc.robot.mesh},
                    initialState(sc, mission_start_W_m));
  // Each rotor's share of the weight at the start (or idle on the ground).
  const physics::RotorBankParams& rp = rotors.params();
  const auto n_rotors = static_cast<double>(rp.size());
  RotorVector omega_start_radps(rotors.count());
  for (std::size_t i = 0; i < rp.size(); ++i) {
    const double omega_hover_radps =
        std::sqrt(sc.robot.mass_kg * sc.plant.mass_scale * sc.physics.gravity_mps2 / (n_rotors * rp[i].k_f));
    omega_start_radps(static_cast<Eigen::Index>(i)) = sc.initial.on_ground ? rp[i].omega_min_radps : omega_hover_radps;
  }
  rotors.setSpeeds(omega_start_radps);
}

Simulation::Simulation(const Scenario& sc, SimulationOptions options)
    : scenario_(sc),
      dt_s_(1.0 / sc.physics.rate_hz),
      control_div_(std::llround(sc.physics.rate_hz / sc.controller.rate_hz)),
      control_dt_s_(dt_s_ * static_cast<double>(control_div_)),
      total_ticks_(std::llround(sc.duration_s * sc.physics.rate_hz)),
      mesh_dir_(std::move(options.mesh_dir)) {
  const bool makes_meshes = missionKind(sc.mission.type).carries_saw || hasScaledMeshes(sc);
  if (makes_meshes && mesh_dir_.empty()) mesh_dir_ = temp_mesh_dir_ = makeTempMeshDir("skyprune-meshes-");
  user_law_ = options.controller != nullptr;
  build(std::move(options.controller));
}

void Simulation::build(std::unique_ptr<control::AttitudeController> law) {
  try {
    plant_scenario_ = withScaledMeshes(scenario_, mesh_dir_);
    // The mission's scene is built from the plant's scenario (the meshes it reads) into the world
    // after the airframe, which stands where the mission starts it.
    std::unique_ptr<Mission> mission = missionKind(scenario_.mission.type).make(plant_scenario_);
    plant_ = std::make_unique<Plant>(plant_scenario_, mission->startPosition_W_m());
    mission_ = std::move(mission);
    mission_->buildScene(plant_->world, mesh_dir_);
    // Where the plant put the robot: for one on the ground, resting on its skids.
    const double rest_z_m = plant_->world.airframeState().p_WB_m.z();
    flight_ = makeFlightStack(scenario_, control_dt_s_, rest_z_m, std::move(law));
  } catch (...) {
    mission_.reset();  // the scene before its world, and its meshes before their folder
    plant_.reset();
    if (!temp_mesh_dir_.empty()) std::filesystem::remove_all(temp_mesh_dir_);
    throw;
  }
  state_ = SimulationState{};
  state_.truth = plant_->world.airframeState();
  state_.w_prev_B_radps = state_.truth.w_WB_B_radps;
  state_.v_prev_W_mps = state_.truth.v_WB_W_mps;
  state_.specific_force_B_mps2 = state_.truth.q_WB.inverse() * Eigen::Vector3d(0.0, 0.0, scenario_.physics.gravity_mps2);
  state_.airborne = !scenario_.initial.on_ground;
}

void Simulation::reset(std::optional<std::uint64_t> seed) {
  if (seed) scenario_.seed = *seed;
  std::unique_ptr<control::AttitudeController> law = flight_->releaseLaw();
  flight_.reset();
  mission_.reset();
  plant_.reset();
  if (!temp_mesh_dir_.empty()) std::filesystem::remove_all(temp_mesh_dir_);
  observers_.clear();
  on_integrated_.clear();
  // A law the caller brought stays; the scenario's own is built anew, as at construction.
  build(user_law_ ? std::move(law) : nullptr);
}

Simulation::~Simulation() {
  mission_.reset();
  plant_.reset();
  if (!temp_mesh_dir_.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(temp_mesh_dir_, ignored);
  }
}

bool Simulation::done() const { return state_.exit_status != ExitStatus::Running; }

void Simulation::addObserver(Observer& observer, std::int64_t every_ticks) {
  observers_.emplace_back(&observer, std::max<std::int64_t>(1, every_ticks));
}

const cutting::CutStatus* Simulation::cutStatus() const { return mission_->cutStatus(); }

RotorVector Simulation::rotorSpeeds_radps() const { return plant_->rotors.speeds_radps(); }

std::vector<PoseBody> Simulation::poseBodies() const {
  std::vector<PoseBody> out;
  PoseBody airframe{"airframe", "airframe", -1, {airframeMeshPath()}, Eigen::Isometry3d::Identity()};
  airframe.pose_W.linear() = state_.truth.q_WB.toRotationMatrix();
  airframe.pose_W.translation() = state_.truth.p_WB_m;
  out.push_back(std::move(airframe));
  mission_->addPoses(out);
  return out;
}

void Simulation::advanceTo(double t_s) {
  const auto until = std::min(total_ticks_, static_cast<std::int64_t>(std::llround(t_s / dt_s_)));
  while (!done() && state_.tick < until) step();
}

// ---------------------------------------------------------------- one tick

void Simulation::step() {
  if (done()) return;
  const FlushDenormalsScope flush_denormals;
  state_.t_s = static_cast<double>(state_.tick) * dt_s_;
  sense();
  if (state_.tick % control_div_ == 0) {
    control();
    if (done()) return;  // the attitude law failed: the run ends here
  }
  notifyObservers();
  actuate();
  cutBeforeStep();
  integrate();
  cutAfterStep();
  advanceClock();
  check();
}

void Simulation::sense() {
  // Each sensor samples on its own schedule; a reading is held between samples.
  plant_->gyro.observe(state_.tick, state_.truth.w_WB_B_radps);
  plant_->attitude_sensor.observe(state_.tick, state_.truth.q_WB);
  plant_->position_sensor.observe(state_.tick, state_.truth);
  plant_->accelerometer.observe(state_.tick, state_.specific_force_B_mps2);
  state_.disturbance_torque_B_Nm = disturbanceTorque_B(scenario_.disturbance, state_.t_s);
}

void Simulation::control() {
  control::FlightReadings& r = state_.readings;
  r.q_WB = plant_->attitude_sensor.read();
  r.gyro_B_radps = plant_->gyro.read();
  r.p_W_m = plant_->position_sensor.read().p_WB_m;
  r.v_W_mps = plant_->position_sensor.read().v_WB_W_mps;
  r.accel_B_mps2 = plant_->accelerometer.read();
  r.contact_sensed = state_.contact_sensed;
  r.contact_blades = state_.contact_blades;
  planMission();
  // A supervisor (skyprune run) watches the law's call: a crash or a hang inside it is named so.
  RunWatch* watch = runWatch();
  if (watch != nullptr) {
    watch->tick.store(state_.tick, std::memory_order_relaxed);
    watch->in_controller_since_ns.store(monotonicNs(), std::memory_order_release);
  }
  std::optional<std::string> failure;
  try {
    flight_->update(r, state_.targets, state_.t_s);
  } catch (const std::exception& e) {
    failure = e.what();
  } catch (...) {  // a plugin may throw anything (an int, a type of its own)
    failure = "threw something that is not a std::exception";
  }
  if (watch != nullptr) watch->in_controller_since_ns.store(0, std::memory_order_release);
  if (failure) {
    state_.exit_status = ExitStatus::ControllerError;
    state_.exit_reason = std::string("attitude controller '") + flight_->law().name() + "' failed: " + *failure;
    return;
  }
  // The true lumped disturbance in the ESO's units: F = theta_dd - b0 u, with theta_dd the true
  // angular acceleration over the last physics step (small-angle: Euler rates ~ body rates) and u
  // the torque the actuators really produced in it (motor lag included). Everything else (external
  // torques, inertia error, gyroscopic and drag torques) is in F. In the contact frame the law's
  // torque includes lambda x_T f, and about the nominal CoM x_CoM f: the truth uses the same frame.
  Eigen::Vector3d actuator_torque_frame_Nm = state_.actuator_torque_B_Nm;
  actuator_torque_frame_Nm.y() += flight_->torquePointX_m() * state_.actuator_thrust_N;
  state_.dist_true_radps2 = state_.w_dot_B_radps2 - flight_->b0().cwiseProduct(actuator_torque_frame_Nm);
  state_.euler_true_rad = eulerZyxFromQuaternion(state_.truth.q_WB);
  mission_->afterControl(state_, flight_->commands());
  recordSample();
  ++state_.control_tick;
}

void Simulation::notifyObservers() {
  for (const auto& [observer, every] : observers_) {
    if (state_.tick % every == 0) observer->onSample(*this);
  }
}

void Simulation::actuate() {
  Plant& p = *plant_;
  if (!scenario_.disturbance.rotor_faults.empty()) {
    // What the rotors make, and what a failure detector has told the allocation so far.
    RotorVector effectiveness = RotorVector::Ones(p.rotors.count());
    RotorVector detected = RotorVector::Ones(p.rotors.count());
    for (const RotorFault& f : scenario_.disturbance.rotor_faults) {
      if (state_.t_s >= f.start_s) effectiveness[f.rotor - 1] *= f.thrust_scale;
      if (f.detection_lag_s && state_.t_s >= f.start_s + *f.detection_lag_s) detected[f.rotor - 1] *= f.thrust_scale;
    }
    p.rotors.setEffectiveness(effectiveness);
    if (detected != flight_->allocator().mixer().effectivenessScale()) flight_->setRotorEffectiveness(detected);
  }
  const control::FlightCommands& cmd = flight_->commands();
  p.rotors.step(cmd.rotor_omega_radps, dt_s_);
  p.ducts.step(cmd.duct_left_N, cmd.duct_right_N, dt_s_);
  const physics::BodyState& truth = state_.truth;
  const physics::RotorWrench rw = p.rotors.wrench(truth.w_WB_B_radps);
  const physics::RotorWrench dw = p.ducts.wrench();
  const Eigen::Vector3d v_air_B =
      truth.q_WB.conjugate() * (truth.v_WB_W_mps - (p.has_wind ? p.wind.at(state_.t_s) : Eigen::Vector3d::Zero()));
  const Eigen::Vector3d F_B = rw.force_B_N + dw.force_B_N + physics::dragForce_B(p.drag, v_air_B);
  const Eigen::Vector3d tau_B =
      rw.torque_B_Nm + dw.torque_B_Nm + physics::dragTorque_B(p.drag, truth.w_WB_B_radps) + state_.disturbance_torque_B_Nm;
  state_.actuator_torque_B_Nm = rw.torque_B_Nm - rw.gyroscopic_B_Nm + dw.torque_B_Nm;
  state_.actuator_thrust_N = rw.force_B_N.z();
  p.world.applyAirframeWrench_B(F_B, tau_B, truth.q_WB);
}

void Simulation::cutBeforeStep() { mission_->beforeStep(state_.t_s, dt_s_); }

void Simulation::integrate() {
  plant_->world.step();
  for (const auto& callback : on_integrated_) callback(*this);
}

void Simulation::cutAfterStep() {
  const std::optional<bool> contact = mission_->afterStep(state_.t_s + dt_s_);
  if (!contact) return;  // no blade is live
  std::vector<unsigned char>& ring = plant_->contact_ring;
  // Each entry holds which blades touched (bit i: blade i), so the allocation pivots about theirs.
  ring[static_cast<std::size_t>(state_.tick) % ring.size()] =
      *contact ? static_cast<unsigned char>(mission_->bladesInContact()) : 0;
  // The oldest entry in the ring is the contact lag_s ago.
  state_.contact_blades = ring[static_cast<std::size_t>(state_.tick + 1) % ring.size()];
  state_.contact_sensed = state_.contact_blades != 0;
}

void Simulation::advanceClock() {
  // The airframe's angular acceleration over the step (the true disturbance's input), and what an
  // accelerometer at the CoM feels over it, the specific force R^T (a + g e3); then the tick.
  const physics::BodyState next = plant_->world.airframeState();
  state_.w_dot_B_radps2 = (next.w_WB_B_radps - state_.w_prev_B_radps) / dt_s_;
  state_.w_prev_B_radps = next.w_WB_B_radps;
  state_.specific_force_B_mps2 =
      next.q_WB.inverse() *
      ((next.v_WB_W_mps - state_.v_prev_W_mps) / dt_s_ + Eigen::Vector3d(0.0, 0.0, scenario_.physics.gravity_mps2));
  state_.v_prev_W_mps = next.v_WB_W_mps;
  ++state_.tick;
  state_.t_s = static_cast<double>(state_.tick) * dt_s_;
}

void Simulation::check() {
  const physics::BodyState next = plant_->world.airframeState();
  if (!finite(next) || next.w_WB_B_radps.norm() > kDivergedRate_radps || next.p_WB_m.norm() > 1e5) {
    state_.exit_status = ExitStatus::Diverged;
    state_.exit_reason = divergedReason(next);
    return;
  }
  // Tilt past the limit: the body z axis' vertical component below cos(limit).
  if ((next.q_WB * Eigen::Vector3d::UnitZ()).z() < kCosCrashTilt) {
    state_.exit_status = ExitStatus::Crashed;
    state_.exit_reason = "tilt exceeded 80 deg";
    return;
  }
  const bool touching = plant_->world.airframeTouchesGround();
  if (!state_.airborne && !touching && next.p_WB_m.z() > plant_->world.airframeBottom_m() + 0.05) state_.airborne = true;
  if (state_.airborne && touching) {
    state_.exit_status = ExitStatus::Crashed;
    state_.exit_reason = "hit the ground";
    return;
  }
  state_.truth = next;
  const Plant& p = *plant_;
  mission_->watch({state_.t_s, dt_s_, state_.tick % control_div_ == 0, p.world, p.rotors, p.ducts}, state_);
  state_.energy_Wh = mission_->energy_Wh();
  if (done()) return;
  const std::optional<double> end_s = mission_->endTime_s();
  if (end_s && state_.t_s >= *end_s) {
    state_.exit_status = ExitStatus::Completed;
    return;
  }
  if (state_.tick >= total_ticks_) state_.exit_status = ExitStatus::Completed;
}

// ---------------------------------------------------------------- the mission and the sample

void Simulation::planMission() {
  const MissionRequest request = mission_->plan(
      {state_.t_s, control_dt_s_, state_.readings, flight_->commands(), scenario_.physics.gravity_mps2, state_.contact_sensed},
      state_.targets);
  state_.path_moving = request.path_moving;
  if (request.restart_contact_sensor) {
    std::fill(plant_->contact_ring.begin(), plant_->contact_ring.end(), 0);
    state_.contact_sensed = false;
    state_.contact_blades = 0;
  }
  state_.phase_index = mission_->phaseIndex();
  state_.cutting = mission_->cutting();
  state_.target = mission_->target();
  // The phases a mission sequences (those with an index), each with the time it began.
  if (state_.phase_index) {
    const char* name = mission_->phaseName({state_.airborne, state_.truth, state_.targets, state_.path_moving});
    if (state_.phases.empty() || state_.phases.back().first != name) state_.phases.emplace_back(name, state_.t_s);
  }
}

void Simulation::recordSample() {
  const physics::BodyState& truth = state_.truth;
  const control::FlightCommands& cmd = flight_->commands();
  TelemetryRow& row = state_.sample;
  row.t_s = state_.t_s;
  row.phase = mission_->phaseName({state_.airborne, truth, state_.targets, state_.path_moving});
  row.target = state_.target;
  row.energy_Wh = state_.energy_Wh;
  mission_->fillSample(row);
  row.euler_rad = state_.euler_true_rad;
  row.euler_ref_rad = cmd.attitude_ref.angle_rad;
  row.w_B_radps = truth.w_WB_B_radps;
  row.p_W_m = truth.p_WB_m;
  row.v_W_mps = truth.v_WB_W_mps;
  row.rotor_radps = plant_->rotors.speeds_radps();
  row.duct_left_N = plant_->ducts.left_N();
  row.duct_right_N = plant_->ducts.right_N();
  row.torque_cmd_Nm = cmd.torque_B_Nm;
  row.eso_dist = cmd.eso_disturbance_radps2;
  row.dist_true = state_.dist_true_radps2;
  row.collective_N = cmd.collective_N;
  row.disturbance_torque_x_Nm = state_.disturbance_torque_B_Nm.x();
  row.disturbance_torque_y_Nm = state_.disturbance_torque_B_Nm.y();
  row.disturbance_torque_z_Nm = state_.disturbance_torque_B_Nm.z();
  row.gamma = cmd.gamma;
  row.allocation_mode = flight_->allocationMode();
  if (const cutting::CutStatus* cs = cutStatus()) {
    row.saw_contact = cs->contact ? 1 : 0;
    row.cut_depth_m = cs->depth_m;
    row.cutting_force_N = cs->main_force_N;
    row.feed_force_N = cs->feed_force_N;
    row.blade_speed_radps = cs->blade_speed_radps;
    row.saw_state = cs->saw_state;
    row.contact_sensed = state_.contact_sensed ? 1 : 0;
    row.blade_tilt_rad = cs->tilt_rad;
    row.motor_current_A = cs->motor_current_A;
  }
  row.saturated = cmd.saturated ? 1 : 0;
}

std::filesystem::path makeTempMeshDir(const std::string& prefix) {
  static std::atomic<unsigned> counter{0};
  return std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()) + "-" + std::to_string(counter++));
}

}  // namespace skyprune::sim
