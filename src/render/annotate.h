// Text and plot overlay drawn onto a rendered frame (OpenCV imgproc only).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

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
  std::string checks_status;
};

/// Where annotate draws, for a frame of the given size; annotate leaves every other pixel untouched.
struct OverlayLayout {
  cv::Rect info_panel;   ///< top left: time, phase, controller, attitude, saw, cut-progress bar
  cv::Rect chart_panel;  ///< bottom right: ESO estimate vs truth strip chart
  cv::Rect status_panel; ///< bottom left: checks status (empty rect when the status text is empty)
};
OverlayLayout overlayLayout(int width, int height, const Overlay& overlay);

/// Draws the overlay onto frame (CV_8UC3 BGR) in place; sizes scale with the frame height, so the text
/// stays legible from 640x360 to 1920x1080.
void annotate(cv::Mat& frame, const Overlay& overlay);

}  // namespace skyprune::render
