// The simulation: a validated scenario stepped one physics tick at a time (docs/reference.md,
// "Library"), and runScenario, the composition the command line uses.
//
// A tick is a short list of named stages, in this order (Simulation::step):
//   sense -> control (every physics/control ticks) -> observers -> actuate -> cut (before the step)
//   -> integrate -> cut (after the step) -> advanceClock -> check
// The mission (sim/missions/mission.h) is called at fixed points of it: its plan in control, its
// engines around the step, its checks in check. The loop names no mission type.
// Time is the integer physics tick k, t = k dt. The controller sees sensor readings, never the truth.
// The only value carried backwards is last tick's achieved/unallocated torque (the ESO's input and
// the PID's anti-windup), inside the flight stack.
//
// A Simulation reads no files but the scenario's meshes and writes none but the meshes its cut
// generates (into a folder it owns and removes, unless the caller names one). Telemetry, the summary
// and the video are observers (sim/observers.h) that runScenario attaches.
#pragma once

#include "control/flight_stack.h"
#include "cutting/cut_engine.h"
#include "physics/world.h"
#include "render/snapshot.h"
#include "sim/config.h"
#include "sim/missions/mission.h"
#include "sim/telemetry.h"
#include "sim/video_recorder.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include "sim/exit_status.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace skyprune::sim {


inline const char* toString(ExitStatus s) { return nameOf(kExitStatusNames, s); }

/// Per-axis statistics of a run (degrees at this edge only).
struct AttitudeStats {
  double max_abs_roll_deg = 0.0, max_abs_pitch_deg = 0.0, max_abs_yaw_error_deg = 0.0;
  double rms_roll_error_deg = 0.0, rms_pitch_error_deg = 0.0, rms_yaw_error_deg = 0.0;
  long samples = 0;
};

/// One target of a pruning job as it went (summary.job.targets[]).
struct TargetReport {
  int branch = -1;                              ///< index in tree.branches
  double diameter_m = 0.0;                      ///< the branch's, at its base
  std::string species;
  int sortie = 1;                               ///< the battery it was flown on (1: the first)
  bool no_route = false;                        ///< skipped: no route clear of the tree and the line
  bool battery_reserve = false;                 ///< skipped: the battery would not have kept its reserve
  double estimate_Wh = 0.0;                     ///< the battery check's estimate for it and the way home
  std::optional<double> transit_start_s, arrive_s, end_s;
  double route_length_m = 0.0;
  std::optional<cutting::CutStatus> cut;        ///< the cut's status (targets reached); several blades: combined
  std::vector<cutting::CutStatus> cut_blades;   ///< several blades: each one's (targets reached), blade 0 first
  AttitudeStats cutting_attitude;               ///< over its cut phase
  std::vector<std::pair<std::string, double>> energy_by_phase_Wh;
  double energy_Wh = 0.0;
  std::optional<Eigen::Vector3d> piece_final_W_m;  ///< where the cut-off piece lies at the end
  std::optional<double> piece_min_line_distance_m;  ///< its closest approach to the line
  std::optional<double> piece_hit_line_s;          ///< when it first entered the line's clearance
};

/// A pruning job's totals and its targets (summary.job).
struct JobReport {
  std::vector<TargetReport> targets;            ///< in the order flown, then those skipped
  std::optional<double> finished_s;             ///< the job's end (back at the start)
  std::vector<std::pair<std::string, double>> energy_by_phase_Wh;
  double energy_Wh = 0.0;
  double battery_capacity_Wh = 0.0;
  bool has_line = false;
  double line_clearance_m = 0.0;
  std::optional<double> min_line_distance_m, min_line_distance_s;  ///< robot (airframe, saw) to the line
  std::optional<double> tree_contact_s;          ///< the airframe first touched the tree (trunk, limb, branch, stump)
  long tree_contact_samples = 0;
  std::optional<double> piece_contact_s;         ///< the airframe first touched a falling piece
  std::vector<std::vector<Eigen::Vector3d>> routes_W_m;  ///< the transit routes planned, in order
};

class Simulation;

/// Called by the simulation after the control stage of every tick that is a multiple of its
/// divisor (physics ticks): telemetry, metrics and video frames each at their own rate.
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void onSample(const Simulation& sim) = 0;
};

/// Everything a run carries from tick to tick that an observer or a caller may read.
struct SimulationState {
  std::int64_t tick = 0;              ///< the physics tick about to run (or the last one, once done)
  double t_s = 0.0;                   ///< tick * dt, always (after step() too)
  physics::BodyState truth;           ///< the airframe before this tick's step
  control::FlightReadings readings;   ///< what the sensors said at the last control tick
  control::FlightTargets targets;     ///< what the mission asked at the last control tick
  Eigen::Vector3d euler_true_rad = Eigen::Vector3d::Zero();  ///< truth as ZYX angles, last control tick
  Eigen::Vector3d dist_true_radps2 = Eigen::Vector3d::Zero();  ///< the true lumped disturbance, ESO units
  Eigen::Vector3d disturbance_torque_B_Nm = Eigen::Vector3d::Zero();
  bool path_moving = false;           ///< the reference is moving (path missions, advance and cut)
  std::optional<int> phase_index;     ///< the mission's own phase (its enum as int), last control tick
  bool cutting = false;               ///< in the mission's cutting phase, last control tick
  int target = -1;                    ///< the branch flown to or cut (tree.branches index), -1 none
  double energy_Wh = 0.0;             ///< drawn from the battery so far (missions that meter it)
  bool contact_sensed = false;        ///< the contact sensor, after its lag
  unsigned contact_blades = 0;        ///< which blades it reports in contact, after its lag (bit i: blade i)
  bool airborne = true;               ///< off the ground (a robot that starts on it: once it left it)
  /// The airframe's body rate after the last step, and its derivative over that step (the true
  /// angular acceleration the ESO's truth is judged by).
  Eigen::Vector3d w_prev_B_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_dot_B_radps2 = Eigen::Vector3d::Zero();
  /// What the actuators really produced over the last step (motor lag included): their torque
  /// (without the rotors' gyroscopic part) and the rotors' thrust along z_B.
  Eigen::Vector3d actuator_torque_B_Nm = Eigen::Vector3d::Zero();
  double actuator_thrust_N = 0.0;
  /// The airframe's velocity after the last step, and the specific force R^T (a + g e3) over it:
  /// what an accelerometer at the centre of mass feels (its truth).
  Eigen::Vector3d v_prev_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force_B_mps2 = Eigen::Vector3d::Zero();
  std::int64_t control_tick = 0;      ///< control ticks run so far
  TelemetryRow sample;                ///< the last control tick as one telemetry row
  ExitStatus exit_status = ExitStatus::Running;
  std::string exit_reason;
  std::vector<std::pair<std::string, double>> phases;  ///< mission phases and their start times
};

struct SimulationOptions {
  /// Where the cut writes the branch meshes it generates; empty: a temporary folder of its own,
  /// removed when the simulation is destroyed.
  std::filesystem::path mesh_dir;
  /// An attitude law in place of the scenario's controller (Python, tests); empty: the scenario's.
  std::unique_ptr<control::AttitudeController> controller;
};

class Simulation {
 public:
  /// Builds the world, the scene and the flight stack. Throws assets::AssetError for a bad mesh,
  /// PluginError for a plugin that cannot be made.
  explicit Simulation(const Scenario& scenario, SimulationOptions options = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Back to the start: the world, the scene, the sensors and the flight stack built anew from the
  /// scenario (with seed in place of the scenario's, when given). The attitude law is kept (it is
  /// restarted at the first control tick); observers are dropped.
  void reset(std::optional<std::uint64_t> seed = std::nullopt);

  /// One physics tick. Does nothing once done().
  void step();
  /// Steps until t_s (the tick nearest it) or the end of the run.
  void advanceTo(double t_s);
  /// The scenario's duration reached, or the run ended (crash, divergence, controller error).
  bool done() const;

  const SimulationState& state() const { return state_; }
  const Scenario& scenario() const { return scenario_; }
  /// The airframe mesh the physics and the video use: robot.mesh, or with robot.mesh_scale other
  /// than 1 a scaled copy of it in the mesh folder.
  const std::string& airframeMeshPath() const { return plant_scenario_.robot.mesh; }
  /// The folder the scene's generated meshes go to (as asked, or its temporary one; empty when none
  /// is made).
  const std::filesystem::path& meshDir() const { return mesh_dir_; }
  /// The live blade's cut (cut missions and jobs); nullptr: none.
  const cutting::CutStatus* cutStatus() const;
  /// The scenario's mission (sim/missions/mission.h).
  const Mission& mission() const { return *mission_; }
  const control::FlightStack& flightStack() const { return *flight_; }
  double dt_s() const { return dt_s_; }
  std::int64_t totalTicks() const { return total_ticks_; }
  std::int64_t controlDivisor() const { return control_div_; }

  /// Calls observer after the control stage of every tick that is a multiple of every_ticks.
  /// The observer must outlive the simulation's stepping.
  void addObserver(Observer& observer, std::int64_t every_ticks);
  /// Adds a callback called after every physics step (for what integrates each tick, such as the
  /// rotor angles of the video and of the poses file), after those added before it.
  void onIntegrated(std::function<void(const Simulation&)> callback) { on_integrated_.push_back(std::move(callback)); }

  /// The render objects of the scene at the current state (the video observer's snapshot).
  render::Snapshot snapshot(const std::vector<std::string>& airframe_parts,
                            const std::vector<double>& rotor_angle_rad,
                            const std::vector<Eigen::Vector3d>& propeller_hub_B_m) const;
  /// Every body of the scene with its pose now: the airframe, then the mission's (Mission::addPoses).
  std::vector<PoseBody> poseBodies() const;
  /// The rotor speeds the motors have now (rad/s), rotor 1 first.
  RotorVector rotorSpeeds_radps() const;

 private:
  struct Plant;  // Bullet world, actuators and sensors

  void sense();
  void control();
  void notifyObservers();
  void actuate();
  void cutBeforeStep();
  void integrate();
  void cutAfterStep();
  void advanceClock();
  void check();

  void build(std::unique_ptr<control::AttitudeController> law);
  void planMission();
  void recordSample();

  Scenario scenario_;
  Scenario plant_scenario_;  ///< scenario_ with the scaled meshes' copies (mesh_scale) in place of the files
  double dt_s_;
  std::int64_t control_div_;
  double control_dt_s_;
  std::int64_t total_ticks_;
  std::filesystem::path mesh_dir_;       ///< as asked, or the temporary folder below
  std::filesystem::path temp_mesh_dir_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<Mission> mission_;  ///< after plant_: its scene goes before the world
  std::unique_ptr<control::FlightStack> flight_;
  std::vector<std::pair<Observer*, std::int64_t>> observers_;
  std::vector<std::function<void(const Simulation&)>> on_integrated_;
  SimulationState state_;
  bool user_law_ = false;  ///< the attitude law came from the caller
};

// ---------------------------------------------------------------- the command line's composition

struct RunOptions {
  std::filesystem::path out_dir;                        ///< empty: write nothing
  std::function<void(double fraction)> progress;        ///< called about every 1 % of the run
  std::function<void(const TelemetryRow&)> on_sample;   ///< every control tick (tests, plots)
  std::optional<VideoOptions> video;                    ///< render, annotate and encode a video
  /// With a video, every frame's snapshot just before it is rendered (tests; what the renderer sees).
  std::function<void(const render::Snapshot&)> on_frame;
  /// The caller (a supervisor) holds out_dir's lock already: the run does not take it again.
  bool folder_held = false;
};

struct RunResult {
  std::string controller_law;  ///< the attitude law's own name (a plugin's or a Python law's, too)
  ExitStatus exit_status = ExitStatus::Completed;
  std::string exit_reason;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;
  AttitudeStats attitude;
  Eigen::Vector3d eso_rms_error_radps2 = Eigen::Vector3d::Zero();
  double rms_position_error_m = 0.0;
  double final_position_error_m = 0.0;
  double hover_collective_N = 0.0;  ///< mean commanded collective over the last second
  double hover_thrust_N = 0.0;      ///< mean rotor thrust actually produced over the last second
  int video_frames = 0;
  std::string render_device;
  std::optional<cutting::CutStatus> cut;       ///< cut missions only (several blades: combinedCutStatus)
  std::vector<cutting::CutStatus> cut_blades;  ///< a cut by several blades: each blade's, blade 0 first
  std::optional<AttitudeStats> cutting_attitude;  ///< over the cut phase
  std::vector<std::pair<std::string, double>> phases;  ///< mission phases and their start times
  std::optional<Eigen::Vector3d> free_piece_final_W_m;  ///< where the cut-off branch piece ended up
  /// Cut missions, from the truth: the mean along-track speed over the 0.5 s before the first
  /// contact, and the mean depth rate while engaged with its spread over 0.1 s windows.
  std::optional<double> approach_speed_mps, feed_speed_mps, feed_speed_sd_mps;
  /// A single cut: when the falling piece first touched the robot, and what it touched ("blade" or
  /// "airframe"; checked at the control rate).
  std::optional<double> piece_strike_s;
  std::string piece_strike_part;
  std::optional<JobReport> job;                 ///< pruning jobs only
  nlohmann::ordered_json summary;
  bool checks_passed = true;
};

/// Runs a validated scenario to the end (or to a crash / divergence) with its observers, and
/// writes the output folder when options.out_dir is set.
/// Throws assets::AssetError for a bad mesh, std::runtime_error for output I/O failures.
RunResult runScenario(const Scenario& scenario, const RunOptions& options = {});

/// Makes `out` ready for a run: created and writable. Returns whether it was created now. Throws
/// ConfigError (bad input) naming the folder.
bool prepareOutputFolder(const std::filesystem::path& out);
/// Removes out when `created` (this run made it) and nothing is left in it.
void removeFolderIfMadeAndEmpty(const std::filesystem::path& out, bool created);
/// Removes what a run writes into its output folder (and their temporary names); the user's other
/// files stay. Call it only holding the folder's lock.
void removeRunOutputs(const std::filesystem::path& out);

/// The output folder of a run whose process ended before its summary (killed by a signal, or an
/// exit inside a controller): telemetry up to its last whole row under its own name, the video's
/// partial file removed, scenario.yaml written if it was not, and a summary.json with `status`
/// and `reason`, the simulated time reached and no statistics (null: they were never computed).
/// Returns that summary. Throws std::runtime_error when the folder cannot be written.
nlohmann::ordered_json finishAbandonedRun(const Scenario& scenario, const std::filesystem::path& out_dir,
                                          ExitStatus status, const std::string& reason, double sim_time_s);

/// Runs sim from where it stands to the end with the observers of options, writes the output folder
/// when options.out_dir is set, and returns the result (its wall time counted from wall_start).
/// Telemetry and metrics cover the ticks run here.
RunResult runSimulation(Simulation& sim, const RunOptions& options,
                        std::chrono::steady_clock::time_point wall_start = std::chrono::steady_clock::now());

/// Writes text to path via a temporary file and a rename.
void writeFileAtomic(const std::filesystem::path& path, const std::string& text);

/// A fresh folder name in the temporary directory for a run's generated meshes, PREFIX + the
/// process id + a per-process counter (unique among this process's runs and its neighbours'; not
/// created here).
std::filesystem::path makeTempMeshDir(const std::string& prefix);

}  // namespace skyprune::sim
