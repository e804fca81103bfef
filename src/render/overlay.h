// What the annotation draws on a frame: plain values, no OpenCV (the loop fills it in).
#pragma once

#include "render/hud.h"

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace skyprune::render {

struct Overlay {
  double t_s = 0;
  std::string phase, controller, saw_state, allocation_mode;
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();      ///< [roll, pitch, yaw]
  Eigen::Vector3d euler_ref_rad = Eigen::Vector3d::Zero();  ///< [roll, pitch, yaw] references
  double cut_depth_m = 0, cut_diameter_m = 0, cutting_force_N = 0, blade_speed_radps = 0;
  /// Recent (estimate, truth) samples, oldest first, e.g. the ESO's pitch disturbance; the newest
  /// samples that fit the chart are drawn.
  std::vector<std::pair<double, double>> eso_history;
  /// The same recent frames for the composite's strip charts, oldest first, one entry per frame
  /// (index-aligned with eso_history): simulated time, attitude error (attitude minus reference:
  /// roll, pitch, yaw wrapped to (-pi, pi]), main cutting force, blade speed.
  std::vector<double> history_t_s;
  std::vector<Eigen::Vector3d> attitude_error_history_rad;
  std::vector<double> cutting_force_history_N, blade_speed_history_radps;
  /// The status line (the cut's, or the run's exit): "" draws none.
  std::string checks_status;
  /// What happened so far (contact, separation or snap, failure, impacts), oldest first: each is a
  /// banner for kBannerSeconds after it and a mark on the charts while it is in their window.
  std::vector<HudEvent> events;
  /// The charts' time window in simulated seconds, ending at t_s: samples are placed by their time,
  /// so that a chart with less history than the window leaves its start empty.
  double chart_window_s = 8.0;
  /// What the inset view (insetRect) shows, e.g. "saw close-up"; "": no inset.
  std::string inset_label;
};

}  // namespace skyprune::render
