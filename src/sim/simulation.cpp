#include "sim/simulation.h"
#include "sim/run_watch.h"

#include "assets/mesh.h"
#include "assets/mesh_check.h"
#include "assets/procedural_mesh.h"
#include "common/denormals.h"

#include <btBulletDynamicsCommon.h>
#include "physics/frames.h"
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

physics::BodyState initialState(const Scenario& sc) {
  physics::BodyState initial;
  initial.p_WB_m = sc.initial.position_m;
  initial.q_WB = quaternionFromEulerZyx({0.0, 0.0, sc.initial.yaw_rad});
  if (sc.initial.on_ground) {
    // Rest on the skids: the lowest point of the mesh just above the ground plane.
    initial.p_WB_m.z() = -assets::meshBounds(assets::loadMeshFile(sc.robot.mesh)).first.z() + physics::kHullMargin_m;
  }
  if (sc.mission.type == MissionType::Cut) initial.p_WB_m = cutGeometry(sc).standoff_p_W_m;  // the mission starts at the stand-off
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

std::filesystem::path makeTempMeshDir() {
  static std::atomic<unsigned> counter{0};
  return std::filesystem::temp_directory_path() /
         ("skyprune-meshes-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
}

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
                          {&sc.robot.saw.blade_mesh, &sc.robot.saw.blade_mesh_scale, "blade_scaled.obj"},
                          {&sc.robot.saw.blade_marks_mesh, &sc.robot.saw.blade_mesh_scale, "blade_marks_scaled.obj"},
                          {&sc.branch.mesh, &sc.branch.mesh_scale, "branch_scaled.obj"}};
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

/// Each rotor's reaction-torque coefficient, rotor 1 first (the power model's).
RotorVector rotorKm(const RotorsConfig& rotors) {
  const std::vector<RotorSpec> all = rotors.rotors();
  RotorVector k_m(static_cast<Eigen::Index>(all.size()));
  for (std::size_t i = 0; i < all.size(); ++i) k_m(static_cast<Eigen::Index>(i)) = all[i].k_m;
  return k_m;
}

}  // namespace

Simulation::Plant::Plant(const Scenario& sc, const std::filesystem::path& mesh_dir)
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
      contact_ring(static_cast<std::size_t>(std::llround(sc.contact_detection.lag_s * sc.physics.rate_hz)) + 1, 0) {
  // The plant: the truth may differ from the robot file the controllers know.
  world.addAirframe({sc.robot.mass_kg * sc.plant.mass_scale, sc.robot.inertia_kgm2 * sc.plant.inertia_scale, sc.robot.mesh},
                    initialState(sc));
  if (sc.mission.type == MissionType::Cut) scene.emplace(buildCutScene(world, sc, mesh_dir));
  if (sc.mission.type == MissionType::PruningJob) job.emplace(buildJobScene(world, sc, mesh_dir));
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
  const bool makes_meshes =
      sc.mission.type == MissionType::Cut || sc.mission.type == MissionType::PruningJob || hasScaledMeshes(sc);
  if (makes_meshes && mesh_dir_.empty()) mesh_dir_ = temp_mesh_dir_ = makeTempMeshDir();
  user_law_ = options.controller != nullptr;
  build(std::move(options.controller));
}

void Simulation::build(std::unique_ptr<control::AttitudeController> law) {
  try {
    plant_scenario_ = withScaledMeshes(scenario_, mesh_dir_);
    plant_ = std::make_unique<Plant>(plant_scenario_, mesh_dir_);
    mission_ = std::make_unique<Mission>();
    if (plant_->scene) {
      mission_->cut.emplace(scenario_, plant_->scene->geometry, plant_->scene->engine->params().motor.noLoadSpeed_radps());
    }
    if (plant_->job) {
      const JobScene& js = *plant_->job;
      mission_->job.emplace(scenario_, js.geometry, js.engines.front()->params().motor.noLoadSpeed_radps());
      Mission::JobLog& log = mission_->job_log;
      const std::size_t n = js.engines.size();
      log.power = {rotorKm(scenario_.robot.rotors), scenario_.robot.power.motor_esc_efficiency,
                   scenario_.robot.power.duct_W_per_N, scenario_.robot.power.avionics_W,
                   scenario_.robot.saw.motor.resistance_ohm};
      log.target_energy.resize(n);
      log.cutting.resize(n);
      log.piece_min_m.resize(n);
      log.piece_hit_s.resize(n);
    }
    // Where the plant put the robot: for one on the ground, resting on its skids.
    const double rest_z_m = plant_->world.airframeState().p_WB_m.z();
    flight_ = makeFlightStack(scenario_, control_dt_s_, rest_z_m, std::move(law));
  } catch (...) {
    plant_.reset();  // the scene's meshes first, then their folder
    if (!temp_mesh_dir_.empty()) std::filesystem::remove_all(temp_mesh_dir_);
    throw;
  }
  state_ = SimulationState{};
  state_.truth = plant_->world.airframeState();
  w_prev_B_radps_ = state_.truth.w_WB_B_radps;
  w_dot_B_radps2_.setZero();
  actuator_torque_Nm_.setZero();
  actuator_thrust_N_ = 0.0;
  airborne_ = !scenario_.initial.on_ground;
}

void Simulation::reset(std::optional<std::uint64_t> seed) {
  if (seed) scenario_.seed = *seed;
  std::unique_ptr<control::AttitudeController> law = flight_->releaseLaw();
  flight_.reset();
  plant_.reset();
  if (!temp_mesh_dir_.empty()) std::filesystem::remove_all(temp_mesh_dir_);
  observers_.clear();
  on_integrated_ = nullptr;
  // A law the caller brought stays; the scenario's own is built anew, as at construction.
  build(user_law_ ? std::move(law) : nullptr);
}

Simulation::~Simulation() {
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

const cutting::CutStatus* Simulation::cutStatus() const {
  if (plant_->job) {
    const int live = mission_->job_log.live;
    return live >= 0 ? &plant_->job->engines[static_cast<std::size_t>(live)]->status() : nullptr;
  }
  return plant_->scene ? &plant_->scene->engine->status() : nullptr;
}

RotorVector Simulation::rotorSpeeds_radps() const { return plant_->rotors.speeds_radps(); }

std::optional<Eigen::Vector3d> Simulation::freePiecePosition_W_m() const {
  std::optional<Eigen::Vector3d> p;
  if (!plant_->scene) return p;
  for (const physics::BranchPiece& piece : plant_->scene->tree->pieces()) {
    if (piece.name == "free") p = piece.p_W_m;
  }
  return p;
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
  check();
}

void Simulation::sense() {
  // Each sensor samples on its own schedule; a reading is held between samples.
  plant_->gyro.observe(state_.tick, state_.truth.w_WB_B_radps);
  plant_->attitude_sensor.observe(state_.tick, state_.truth.q_WB);
  plant_->position_sensor.observe(state_.tick, state_.truth);
  state_.disturbance_torque_B_Nm = disturbanceTorque_B(scenario_.disturbance, state_.t_s);
}

void Simulation::control() {
  control::FlightReadings& r = state_.readings;
  r.q_WB = plant_->attitude_sensor.read();
  r.gyro_B_radps = plant_->gyro.read();
  r.p_W_m = plant_->position_sensor.read().p_WB_m;
  r.v_W_mps = plant_->position_sensor.read().v_WB_W_mps;
  r.contact_sensed = state_.contact_sensed;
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
  Eigen::Vector3d actuator_torque_frame_Nm = actuator_torque_Nm_;
  actuator_torque_frame_Nm.y() += flight_->torquePointX_m() * actuator_thrust_N_;
  state_.dist_true_radps2 = w_dot_B_radps2_ - flight_->b0().cwiseProduct(actuator_torque_frame_Nm);
  state_.euler_true_rad = eulerZyxFromQuaternion(state_.truth.q_WB);
  if (mission_->job && state_.job_phase == static_cast<int>(JobMission::Phase::Cut) && mission_->job_log.live >= 0) {
    mission_->job_log.cutting[static_cast<std::size_t>(mission_->job_log.live)].add(
        state_.euler_true_rad, flight_->commands().attitude_ref.angle_rad);
  }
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
  actuator_torque_Nm_ = rw.torque_B_Nm - rw.gyroscopic_B_Nm + dw.torque_B_Nm;
  actuator_thrust_N_ = rw.force_B_N.z();
  p.world.applyAirframeWrench_B(F_B, tau_B, truth.q_WB);
}

void Simulation::cutBeforeStep() {
  if (plant_->scene) plant_->scene->engine->beforeStep(state_.t_s, dt_s_);
  if (plant_->job && mission_->job_log.live >= 0) {
    // Only the engine of the branch flown to drives the saw and works the wood.
    plant_->job->engines[static_cast<std::size_t>(mission_->job_log.live)]->beforeStep(state_.t_s, dt_s_);
  }
}

void Simulation::integrate() {
  plant_->world.step();
  if (on_integrated_) on_integrated_(*this);
}

void Simulation::cutAfterStep() {
  cutting::CutEngine* live = nullptr;
  if (plant_->scene) live = plant_->scene->engine.get();
  if (plant_->job && mission_->job_log.live >= 0) live = plant_->job->engines[static_cast<std::size_t>(mission_->job_log.live)].get();
  if (live == nullptr) return;
  cutting::CutEngine& engine = *live;
  engine.afterStep(state_.t_s + dt_s_);
  std::vector<char>& ring = plant_->contact_ring;
  ring[static_cast<std::size_t>(state_.tick) % ring.size()] = engine.status().contact ? 1 : 0;
  // The oldest entry in the ring is the contact lag_s ago.
  state_.contact_sensed = ring[static_cast<std::size_t>(state_.tick + 1) % ring.size()] != 0;
}

void Simulation::check() {
  const physics::BodyState next = plant_->world.airframeState();
  w_dot_B_radps2_ = (next.w_WB_B_radps - w_prev_B_radps_) / dt_s_;
  w_prev_B_radps_ = next.w_WB_B_radps;
  ++state_.tick;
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
  if (!airborne_ && !touching && next.p_WB_m.z() > plant_->world.airframeBottom_m() + 0.05) airborne_ = true;
  if (airborne_ && touching) {
    state_.exit_status = ExitStatus::Crashed;
    state_.exit_reason = "hit the ground";
    return;
  }
  state_.truth = next;
  if (plant_->job) {
    watchJob();
    if (done()) return;
    // The job over and a second of hover after it: the run ends there.
    const std::optional<double> finished_s = mission_->job->finishedTime_s();
    if (finished_s && static_cast<double>(state_.tick) * dt_s_ >= *finished_s + 1.0) {
      state_.exit_status = ExitStatus::Completed;
      return;
    }
  }
  if (state_.tick >= total_ticks_) state_.exit_status = ExitStatus::Completed;
}

void Simulation::watchJob() {
  Mission::JobLog& log = mission_->job_log;
  JobScene& js = *plant_->job;
  const double t_s = static_cast<double>(state_.tick) * dt_s_;  // the end of the step just taken
  // Energy over the step: the rotors, ducts and saw as they ran through it.
  const cutting::CutStatus* cs = cutStatus();
  const PowerDraw pd = electricalPower(log.power, plant_->rotors.speeds_radps(), plant_->ducts.left_N(),
                                       plant_->ducts.right_N(), cs ? cs->motor_torque_Nm : 0.0,
                                       cs ? cs->blade_speed_radps : 0.0, cs ? cs->motor_current_A : 0.0);
  const auto phase = static_cast<std::size_t>(state_.job_phase.value_or(static_cast<int>(JobMission::Phase::Hover)));
  log.energy.add(pd.total_W(), dt_s_, phase);
  if (state_.job_target >= 0) log.target_energy[static_cast<std::size_t>(state_.job_target)].add(pd.total_W(), dt_s_, phase);
  state_.energy_Wh = log.energy.total_Wh();
  if (state_.energy_Wh >= scenario_.robot.power.battery_capacity_Wh) {
    state_.exit_status = ExitStatus::BatteryEmpty;
    char buf[96];
    std::snprintf(buf, sizeof buf, "battery empty: %.4g Wh drawn of %.4g Wh", state_.energy_Wh,
                  scenario_.robot.power.battery_capacity_Wh);
    state_.exit_reason = buf;
    return;
  }
  if (state_.tick % control_div_ != 0) return;
  // Safety from the bodies' shapes, every control tick: the robot and each falling piece against
  // the line, the airframe against the tree.
  if (!js.line->empty()) {
    const double beyond_m = log.min_line_m.value_or(std::numeric_limits<double>::infinity());
    const double d_m = std::min(js.line->distance_m(plant_->world.airframeBody(), beyond_m),
                                js.line->distance_m(js.saw->body(), beyond_m));
    if (d_m < beyond_m) {
      log.min_line_m = d_m;
      log.min_line_s = t_s;
    }
    for (std::size_t i = 0; i < js.trees.size(); ++i) {
      const btRigidBody* piece = js.trees[i]->freePiece();
      if (piece == nullptr) continue;
      const double piece_beyond_m = log.piece_min_m[i].value_or(std::numeric_limits<double>::infinity());
      const double piece_m = js.line->distance_m(*piece, piece_beyond_m);
      if (piece_m < piece_beyond_m) log.piece_min_m[i] = piece_m;
      if (piece_m < scenario_.power_line.clearance_m && !log.piece_hit_s[i]) log.piece_hit_s[i] = t_s;
    }
  }
  // A falling piece is no tree: a contact with one is logged on its own.
  auto is_piece = [&](const btCollisionObject* o) {
    return std::any_of(js.trees.begin(), js.trees.end(), [&](const auto& tree) { return o == tree->freePiece(); });
  };
  if (plant_->world.airframeTouches([&](const btCollisionObject* o) { return !is_piece(o); })) {
    ++log.tree_contact_samples;
    if (!log.tree_contact_s) log.tree_contact_s = t_s;
  }
  if (!log.piece_contact_s && plant_->world.airframeTouches(is_piece)) log.piece_contact_s = t_s;
}

std::optional<JobReport> Simulation::jobReport() const {
  if (!mission_->job) return std::nullopt;
  const Mission::JobLog& log = mission_->job_log;
  const JobScene& js = *plant_->job;
  JobReport r;
  r.finished_s = mission_->job->finishedTime_s();
  for (std::size_t p = 0; p < JobMission::kPhaseCount; ++p) {
    r.energy_by_phase_Wh.emplace_back(JobMission::name(static_cast<JobMission::Phase>(p)), log.energy.bucket_Wh(p));
  }
  r.energy_Wh = log.energy.total_Wh();
  r.battery_capacity_Wh = scenario_.robot.power.battery_capacity_Wh;
  r.has_line = !js.line->empty();
  r.line_clearance_m = scenario_.power_line.clearance_m;
  r.min_line_distance_m = log.min_line_m;
  r.min_line_distance_s = log.min_line_s;
  r.tree_contact_s = log.tree_contact_s;
  r.tree_contact_samples = log.tree_contact_samples;
  r.piece_contact_s = log.piece_contact_s;
  for (const Route& route : mission_->job->routes()) r.routes_W_m.push_back(route.points_W_m);
  std::vector<bool> listed(js.trees.size(), false);
  auto report = [&](const JobMission::Visit* v, std::size_t b) {
    TargetReport t;
    t.branch = static_cast<int>(b);
    listed[b] = true;
    if (v != nullptr) {
      t.no_route = v->no_route;
      t.battery_reserve = v->battery_reserve;
      t.estimate_Wh = v->estimate_Wh;
      t.transit_start_s = v->transit_start_s;
      t.arrive_s = v->arrive_s;
      t.end_s = v->end_s;
      t.route_length_m = v->route_length_m;
    }
    if (t.arrive_s) {
      t.cut = js.engines[b]->status();
      t.cutting_attitude = log.cutting[b].stats();
    }
    for (std::size_t p = 0; p < JobMission::kPhaseCount; ++p) {
      const double e = log.target_energy[b].bucket_Wh(p);
      if (e > 0.0) t.energy_by_phase_Wh.emplace_back(JobMission::name(static_cast<JobMission::Phase>(p)), e);
    }
    t.energy_Wh = log.target_energy[b].total_Wh();
    for (const physics::BranchPiece& piece : js.trees[b]->pieces()) {
      if (piece.name == "free") t.piece_final_W_m = piece.p_W_m;
    }
    t.piece_min_line_distance_m = log.piece_min_m[b];
    t.piece_hit_line_s = log.piece_hit_s[b];
    r.targets.push_back(std::move(t));
  };
  for (const JobMission::Visit& v : mission_->job->visits()) report(&v, static_cast<std::size_t>(v.branch));
  for (std::size_t b = 0; b < listed.size(); ++b) {
    if (!listed[b]) report(nullptr, b);  // never reached: the run ended first
  }
  return r;
}

// ---------------------------------------------------------------- the mission and the sample

void Simulation::planMission() {
  const Scenario& sc = scenario_;
  const double t_s = state_.t_s;
  control::FlightTargets& t = state_.targets;
  const MissionPoint path = missionPoint(sc.mission, t_s);
  t.p_ref_W_m = path.p_W_m;
  t.v_ref_W_mps = path.v_W_mps;
  state_.path_moving = path.moving;
  t.hold_pitch_level = false;
  t.duct_feed_N = sc.mission.duct_feed_N;
  if (mission_->job) planJob();
  if (mission_->cut) {
    cutting::CutEngine& engine = *plant_->scene->engine;
    const cutting::CutStatus& cs = engine.status();
    mission_->plan = mission_->cut->update({t_s, state_.readings.p_W_m, state_.readings.v_W_mps, cs.blade_speed_radps,
                                            state_.contact_sensed, cs.separated(),
                                            cs.failure != cutting::CutFailure::None},
                                           control_dt_s_);
    const CutMission::Output& plan = *mission_->plan;
    t.p_ref_W_m = plan.p_ref_W_m;
    t.v_ref_W_mps = plan.v_ref_W_mps;
    state_.path_moving = plan.hold_pitch_level;
    t.hold_pitch_level = plan.hold_pitch_level;
    t.duct_feed_N = plan.duct_feed_N;
    engine.setMotorEnabled(plan.saw_on);
    state_.cut_phase = static_cast<int>(plan.phase);
    if (state_.phases.empty() || state_.phases.back().first != CutMission::name(plan.phase)) {
      state_.phases.emplace_back(CutMission::name(plan.phase), t_s);
    }
    if (plan.missed) engine.markMissed(t_s);
  }
  const bool tracking = sc.mission.type == MissionType::Tracking;
  const AxisTarget yaw = evaluateReference(sc.reference.yaw, t_s);
  // The ducts' feed thrust is a known force: cancel it by feed-forward rather than integrator (in a
  // cut the feed is the point: it pushes the blade through the wood).
  const bool cut_mission = mission_->cut.has_value() || mission_->job.has_value();
  t.a_ref_W_mps2 = -(state_.readings.q_WB * Eigen::Vector3d(cut_mission ? 0.0 : sc.mission.duct_feed_N, 0.0, 0.0)) /
                   sc.robot.mass_kg;
  t.a_ref_W_mps2.z() = 0.0;
  t.yaw_rad = yaw.angle_rad + sc.initial.yaw_rad;
  t.yaw_rate_radps = yaw.rate_radps;
  t.yaw_accel_radps2 = yaw.accel_radps2;
  if (mission_->job) {
    t.yaw_rad = mission_->job_plan_yaw_rad;
    t.yaw_rate_radps = mission_->job_plan_yaw_rate_radps;
    t.yaw_accel_radps2 = 0.0;
  }
  t.roll_pitch.reset();
  if (tracking) {
    const AxisTarget roll = evaluateReference(sc.reference.roll, t_s);
    const AxisTarget pitch = evaluateReference(sc.reference.pitch, t_s);
    t.roll_pitch = control::AttitudeTargets{{roll.angle_rad, pitch.angle_rad, 0.0},
                                            {roll.rate_radps, pitch.rate_radps, 0.0},
                                            {roll.accel_radps2, pitch.accel_radps2, 0.0}};
  }
}

void Simulation::planJob() {
  const double t_s = state_.t_s;
  control::FlightTargets& t = state_.targets;
  Mission::JobLog& log = mission_->job_log;
  JobScene& js = *plant_->job;
  const cutting::CutEngine* engine = log.live >= 0 ? js.engines[static_cast<std::size_t>(log.live)].get() : nullptr;
  const cutting::CutStatus* cs = engine != nullptr ? &engine->status() : nullptr;
  const JobMission::Output plan =
      mission_->job->update({t_s, state_.readings.p_W_m, state_.readings.v_W_mps, js.saw->speed_radps(),
                             state_.contact_sensed, cs != nullptr && cs->separated(),
                             cs != nullptr && cs->failure != cutting::CutFailure::None, state_.energy_Wh},
                            control_dt_s_);
  if (plan.target >= 0 && plan.target != log.live) {
    // On to the next branch: the last one's saw is off already (backed off); the new one's engine
    // runs from here, and the contact sensor starts clear.
    if (log.live >= 0) js.engines[static_cast<std::size_t>(log.live)]->setMotorEnabled(false);
    log.live = plan.target;
    std::fill(plant_->contact_ring.begin(), plant_->contact_ring.end(), 0);
    state_.contact_sensed = false;
  }
  t.p_ref_W_m = plan.p_ref_W_m;
  t.v_ref_W_mps = plan.v_ref_W_mps;
  state_.path_moving = plan.hold_pitch_level || plan.phase == JobMission::Phase::Transit ||
                       plan.phase == JobMission::Phase::Return;
  t.hold_pitch_level = plan.hold_pitch_level;
  t.duct_feed_N = plan.duct_feed_N;
  if (log.live >= 0) {
    cutting::CutEngine& live = *js.engines[static_cast<std::size_t>(log.live)];
    live.setMotorEnabled(plan.saw_on);
    if (plan.missed) live.markMissed(t_s);
  }
  mission_->job_plan_yaw_rad = plan.yaw_rad;
  mission_->job_plan_yaw_rate_radps = plan.yaw_rate_radps;
  state_.job_phase = static_cast<int>(plan.phase);
  state_.job_target = plan.target;
  const char* name = JobMission::name(plan.phase);
  if (state_.phases.empty() || state_.phases.back().first != name) state_.phases.emplace_back(name, t_s);
}

void Simulation::recordSample() {
  const Scenario& sc = scenario_;
  const physics::BodyState& truth = state_.truth;
  const control::FlightCommands& cmd = flight_->commands();
  TelemetryRow& row = state_.sample;
  row.t_s = state_.t_s;
  if (state_.job_phase) {
    row.phase = JobMission::name(static_cast<JobMission::Phase>(*state_.job_phase));
    row.target = state_.job_target;
    row.energy_Wh = state_.energy_Wh;
  } else if (state_.cut_phase) {
    row.phase = CutMission::name(static_cast<CutMission::Phase>(*state_.cut_phase));
  } else if (sc.mission.type == MissionType::Tracking) {
    row.phase = "tracking";
  } else if (!airborne_) {
    row.phase = "takeoff";
  } else if (sc.initial.on_ground && truth.p_WB_m.z() < state_.targets.p_ref_W_m.z() - 0.2 && !state_.path_moving) {
    row.phase = "takeoff";
  } else {
    row.phase = state_.path_moving ? "path" : "hover";
  }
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

}  // namespace skyprune::sim
