// What watches a Simulation at its own rate: the telemetry writer, the run's metrics (the summary's
// numbers), the video, and a caller's per-sample callback. Each is an Observer (sim/simulation.h)
// that runScenario attaches; a library user may attach any of them, or their own.
#pragma once

#include "render/frame_sink.h"
#include "sim/simulation.h"

#include <array>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace skyprune::sim {

/// Writes the last control tick's row to telemetry.csv (attach at the telemetry rate).
class TelemetryObserver final : public Observer {
 public:
  explicit TelemetryObserver(TelemetryWriter& writer) : writer_(writer) {}
  void onSample(const Simulation& sim) override { writer_.write(sim.state().sample); }

 private:
  TelemetryWriter& writer_;
};

/// Hands every control tick's row to a callback (tests, plots).
class SampleCallbackObserver final : public Observer {
 public:
  explicit SampleCallbackObserver(std::function<void(const TelemetryRow&)> f) : f_(std::move(f)) {}
  void onSample(const Simulation& sim) override { f_(sim.state().sample); }

 private:
  std::function<void(const TelemetryRow&)> f_;
};

/// Attitude error statistics over a run (the running max and sum of squares).
class AttitudeAccumulator {
 public:
  void add(const Eigen::Vector3d& euler_rad, const Eigen::Vector3d& ref_rad);
  AttitudeStats stats() const;

 private:
  double max_roll_ = 0, max_pitch_ = 0, max_yaw_err_ = 0;
  Eigen::Vector3d sum_sq_ = Eigen::Vector3d::Zero();
  long n_ = 0;
};

/// What a cut mission flew, from the truth (summary.cut): the mean along-track speed over the
/// 0.5 s before the blade first touched the bark, and the depth rate while the kerf held the blade.
class FeedMeter {
 public:
  static constexpr double kApproachWindow_s = 0.5;
  /// Depth rate spread: over consecutive windows of this length.
  static constexpr double kRateWindow_s = 0.1;
  void add(double t_s, double x_along_m, const cutting::CutStatus* cut);
  /// Over the kApproachWindow_s before the first touch of blade and bark.
  std::optional<double> approachSpeed_mps() const;
  struct FeedSpeed {
    double mean_mps, sd_mps;
  };
  std::optional<FeedSpeed> feedSpeed() const;

 private:
  std::vector<std::pair<double, double>> along_;  ///< (t, x): the truth, along track
  std::vector<std::pair<double, double>> depth_;  ///< (t, depth) while engaged, before the separation
  std::optional<double> touch_s_;                 ///< the blade first touched the bark (before the kerf engages)

 public:
  std::optional<double> touch_s() const { return touch_s_; }
};

/// The run's metrics at every control tick: attitude errors (whole run and cut phase), the ESO's
/// error against the true disturbance, position errors and the mean lift over the last second.
class MetricsObserver final : public Observer {
 public:
  void onSample(const Simulation& sim) override;
  /// Fills the result's metrics from what was observed and the simulation's end state.
  void finish(const Simulation& sim, RunResult& result) const;

 private:
  AttitudeAccumulator all_, cutting_;
  Eigen::Vector3d eso_err_sq_ = Eigen::Vector3d::Zero();
  long eso_samples_ = 0;
  double pos_err_sq_ = 0.0;
  long pos_samples_ = 0;
  double collective_sum_N_ = 0.0, thrust_sum_N_ = 0.0;
  long collective_samples_ = 0;
  double final_position_error_m_ = 0.0;
};

/// Renders, annotates and encodes the video's frames (attach at every tick): frame k at the physics
/// tick nearest k / fps, llround(k * physics_rate / fps), so that the video runs at exactly fps and
/// lasts as long as the simulated time. The rotors' angles are integrated every physics tick from
/// their simulated speeds.
class VideoObserver final : public Observer {
 public:
  VideoObserver(Simulation& sim, std::unique_ptr<render::FrameSink> sink, double fps,
                std::function<void(const render::Snapshot&)> on_frame = {});
  void onSample(const Simulation& sim) override;
  /// Finishes the file; the frame count.
  int close();
  std::string device() const { return sink_->device(); }

 private:
  render::Overlay overlay(const Simulation& sim) const;
  /// Every tick: the live cut's contact, separation (or snap), failure and impacts on the blade
  /// after the separation, as the HUD's events.
  void watchEvents(const Simulation& sim);

  static constexpr std::size_t kHistoryFrames = 240;  ///< the charts' frames (8 s at 30 frames/s)

  /// The tick of frame k.
  std::int64_t frameTick(std::int64_t k) const;

  std::unique_ptr<render::FrameSink> sink_;
  double ticks_per_frame_;          ///< physics_rate / fps, not rounded
  double fps_;
  std::int64_t next_frame_ = 0;     ///< k of the next frame due
  std::function<void(const render::Snapshot&)> on_frame_;
  std::vector<std::string> airframe_parts_;
  std::vector<double> rotor_angle_rad_;             ///< about +z_B, for the propellers drawn, rotor 1 first
  std::vector<double> rotor_spin_;                  ///< +1 CCW, -1 CW
  std::vector<Eigen::Vector3d> propeller_hub_B_m_;
  std::vector<std::pair<double, double>> eso_history_;  ///< pitch z3 against the truth, last 240 frames
  /// The composite's strip charts, the same frames: time, attitude error, cutting force, blade speed.
  std::vector<double> history_t_s_, cutting_force_history_N_, blade_speed_history_radps_;
  std::vector<Eigen::Vector3d> attitude_error_history_rad_;
  double depth_reached_m_ = 0.0;                        ///< the deepest cut so far (the HUD keeps it after separation)
  double separation_depth_fraction_ = 0.0;              ///< depth over diameter when the live cut separated
  int last_target_ = -1;                                ///< a job's target when last looked at
  std::vector<render::HudEvent> events_;                ///< the charts' window and the banners up
  std::optional<double> seen_contact_s_, seen_separation_s_, seen_failure_s_, last_impact_s_;
  std::deque<std::pair<double, double>> blade_window_;  ///< (t, blade speed) over the impact window, after separation
};

}  // namespace skyprune::sim
