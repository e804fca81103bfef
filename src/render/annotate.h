// Text and plot overlay drawn onto a rendered frame (OpenCV imgproc only).
#pragma once

#include "render/overlay.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

namespace skyprune::render {

/// Where annotate draws, for a frame of the given size; annotate leaves every other pixel untouched.
struct OverlayLayout {
  cv::Rect info_panel;    ///< top left: time, controller, phase, attitude, saw, cut-progress bar
  cv::Rect chart_panel;   ///< bottom left: the ESO's estimate against the truth, with a time axis
  cv::Rect status_panel;  ///< under the info panel: the status line (empty when its text is empty)
  cv::Rect inset_panel;   ///< bottom, right of the chart: the inset view's frame (empty without an inset)
  cv::Rect banner_panel;  ///< top, right of the info panel: the events of the last kBannerSeconds (empty when none)
};
OverlayLayout overlayLayout(int width, int height, const Overlay& overlay);

/// Where the default camera's inset view goes in a width x height frame: right of the ESO chart at
/// the bottom, 30 % of the frame's width and height (even sides), over the ground under the robot.
cv::Rect insetRect(int width, int height);

/// Draws the overlay onto frame (CV_8UC3 BGR) in place; sizes scale with the frame height, so the text
/// stays legible from 640x360 to 1920x1080.
void annotate(cv::Mat& frame, const Overlay& overlay);

/// The composite's fourth tile (`tile`, the frame's free quadrant): the HUD in a tile of its own at
/// the top (annotate's info panel and the status line), under it the strip charts, each with its
/// quantity, unit and time axis: attitude errors (roll, pitch, yaw; deg), cutting force (N), blade
/// speed (rad/s), the ESO's pitch disturbance estimate against the truth (rad/s^2).
struct CompositeLayout {
  cv::Rect hud;                  ///< the HUD tile
  cv::Rect charts;               ///< the chart tile, holding the four charts
  std::vector<cv::Rect> chart;   ///< attitude errors, cutting force, blade speed, ESO, in that order
};
CompositeLayout compositeLayout(const cv::Rect& tile);

/// Draws the composite's HUD and charts into `tile` of frame (CV_8UC3 BGR); every pixel outside the
/// tile stays as it was. Text scales with the tile's height, as annotate's with the frame's.
void annotateComposite(cv::Mat& frame, const cv::Rect& tile, const Overlay& overlay);

}  // namespace skyprune::render
