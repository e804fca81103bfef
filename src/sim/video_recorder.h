// Headless video of a run: at every frame tick the loop hands a plain snapshot of the world and the
// overlay values; this renders (render/renderer.h), annotates and encodes them. Constructed only
// when a video is asked for, so a run without one never touches EGL.
#pragma once

#include "render/annotate.h"
#include "render/renderer.h"
#include "render/snapshot.h"
#include "render/video_writer.h"
#include "sim/config.h"

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace skyprune::sim {

struct VideoOptions {
  bool mp4 = true;                   ///< write an MP4 (H.264, yuv420p)
  std::filesystem::path file;        ///< where; empty: the run folder's video.mp4
  std::filesystem::path frames_dir;  ///< also write each frame as PNG here; empty: none
  std::string camera = "chase";      ///< chase | side | saw
  int width = 1280, height = 720;
  double fps = 30.0;                 ///< rounded to a whole number of physics ticks per frame
};

class VideoRecorder {
 public:
  /// Throws render::RenderError (no EGL, no encoder) or std::invalid_argument (unknown camera).
  VideoRecorder(const VideoOptions& o, double frame_rate_hz);
  void frame(const render::Snapshot& snapshot, const render::Overlay& overlay);
  void close();
  int frames() const { return frames_; }
  const std::string& device() const { return renderer_->description(); }

 private:
  VideoOptions o_;
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<render::VideoWriter> writer_;
  int frames_ = 0;
};

}  // namespace skyprune::sim
