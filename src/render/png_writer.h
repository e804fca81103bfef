// PNG files of rendered frames, written with libpng (8-bit RGB, no interlace).
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>

namespace skyprune::render {

/// Writes `bgr` (CV_8UC3, BGR as the renderer returns it) to `path` as an 8-bit RGB PNG.
/// Throws std::runtime_error naming the file when it cannot be created or written.
void writePng(const std::filesystem::path& path, const cv::Mat& bgr);

}  // namespace skyprune::render
