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
  cv::Rect info_panel;   ///< top left: time, phase, controller, attitude, saw, cut-progress bar
  cv::Rect chart_panel;  ///< bottom right: ESO estimate vs truth strip chart
  cv::Rect status_panel; ///< bottom left: checks status (empty rect when the status text is empty)
};
OverlayLayout overlayLayout(int width, int height, const Overlay& overlay);

/// Draws the overlay onto frame (CV_8UC3 BGR) in place; sizes scale with the frame height, so the text
/// stays legible from 640x360 to 1920x1080.
void annotate(cv::Mat& frame, const Overlay& overlay);

}  // namespace skyprune::render
