// Where the loop's frames go when a video is asked for: the renderer, the annotation and the
// encoder behind a small interface. It lives in a module (libskyprune_video.so) loaded only when a
// run asks for a video, so that a plain run neither starts EGL nor pays at start-up for the
// shared libraries EGL and FFmpeg bring.
#pragma once

#include "render/overlay.h"
#include "render/snapshot.h"

#include <filesystem>
#include <string>

namespace skyprune::render {

struct VideoOptions {
  bool mp4 = true;                   ///< write an MP4 (H.264, yuv420p)
  std::filesystem::path file;        ///< where; empty: the run folder's video.mp4
  std::filesystem::path frames_dir;  ///< also write each frame as PNG here; empty: none
  std::string camera = "cut";        ///< cut | chase | side | saw | composite
  int width = 1280, height = 720;
  /// Frames per second of video time (= simulated time): frame k shows the physics tick nearest
  /// k / fps, and the file's rate is exactly fps (30 -> 30/1).
  double fps = 30.0;
  int crf = 23;                      ///< x264 constant rate factor, 0 (lossless) .. 51
  std::string preset = "veryfast";   ///< x264 speed preset, superfast .. placebo
  /// full: 4x multisampling and a 2048 px sun shadow map; preview: neither (about twice the frames
  /// per second on a CPU renderer, for quick looks and CI artifacts).
  std::string quality = "full";
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void frame(const Snapshot& snapshot, const Overlay& overlay) = 0;
  virtual void close() = 0;
  virtual int frames() const = 0;
  virtual std::string device() const = 0;
};

}  // namespace skyprune::render

/// The module's entry point: a new sink, or nullptr with the reason in `error` (size `error_len`).
extern "C" skyprune::render::FrameSink* skyprune_create_frame_sink(const skyprune::render::VideoOptions* options,
                                                                   double frame_rate_hz, char* error,
                                                                   unsigned long error_len);
