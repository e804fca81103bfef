// The simulation loop: scenario in, telemetry and a summary out (design/architecture.md, "One tick").
//
// Time is the integer physics tick k, t = k dt. The controller runs every physics_rate/control_rate
// ticks and sees sensor readings, never the truth. The only value carried backwards is last tick's
// achieved/unallocated torque (the ESO's input and the PID's anti-windup).
#pragma once

#include "cutting/cut_engine.h"
#include "render/snapshot.h"
#include "sim/config.h"
#include "sim/telemetry.h"
#include "sim/video_recorder.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <utility>
#include <vector>
#include <string>

namespace skyprune::sim {

struct RunOptions {
  std::filesystem::path out_dir;                        ///< empty: write nothing
  std::function<void(double fraction)> progress;        ///< called about every 1 % of the run
  std::function<void(const TelemetryRow&)> on_sample;   ///< every control tick (tests, plots)
  std::optional<VideoOptions> video;                    ///< render, annotate and encode a video
  /// With a video, every frame's snapshot just before it is rendered (tests; what the renderer sees).
  std::function<void(const render::Snapshot&)> on_frame;
};

/// Per-axis statistics of a run (degrees at this edge only).
struct AttitudeStats {
  double max_abs_roll_deg = 0.0, max_abs_pitch_deg = 0.0, max_abs_yaw_error_deg = 0.0;
  double rms_roll_error_deg = 0.0, rms_pitch_error_deg = 0.0, rms_yaw_error_deg = 0.0;
  long samples = 0;
};

struct RunResult {
  std::string exit_status = "completed";  ///< completed | crashed | diverged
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
  std::optional<cutting::CutStatus> cut;       ///< cut missions only
  std::optional<AttitudeStats> cutting_attitude;  ///< over the cut phase
  std::vector<std::pair<std::string, double>> phases;  ///< mission phases and their start times
  std::optional<Eigen::Vector3d> free_piece_final_W_m;  ///< where the cut-off branch piece ended up
  nlohmann::ordered_json summary;
  bool checks_passed = true;
};

/// Runs a validated scenario to the end (or to a crash / divergence).
/// Throws physics::AssetError for a bad mesh, std::runtime_error for output I/O failures.
RunResult runScenario(const Scenario& scenario, const RunOptions& options = {});

/// Writes text to path via a temporary file and a rename.
void writeFileAtomic(const std::filesystem::path& path, const std::string& text);

}  // namespace skyprune::sim
