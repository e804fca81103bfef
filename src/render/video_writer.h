// H.264 MP4 output of rendered frames through OpenCV's FFmpeg backend.
// Frames go to PATH.tmp.mp4 and are renamed to PATH by close(): a killed run leaves no file at PATH
// that looks complete.
#pragma once

#include "render/render_error.h"

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <string>

namespace skyprune::render {

class VideoWriter {
 public:
  /// Opens the encoder (fourcc avc1, CAP_FFMPEG). width, height in pixels; fps > 0.
  /// Throws RenderError if OpenCV has no FFmpeg H.264 encoder or the file cannot be created.
  VideoWriter(const std::string& path, int width, int height, double fps);
  /// Without close(), the temporary file is left under its temporary name (never renamed).
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame: CV_8UC3 BGR of exactly width x height. Throws RenderError otherwise or after close().
  void write(const cv::Mat& bgr);
  /// Finishes the file and renames it to the final path. Idempotent. Throws RenderError if the rename fails.
  void close();
  int frames() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_path_;
  int width_, height_;
  int frames_ = 0;
  bool closed_ = false;
  cv::VideoWriter writer_;
};

}  // namespace skyprune::render
