// Opening the video module (render/frame_sink.h) for a run that asks for a video.
#pragma once

#include "render/frame_sink.h"

#include <memory>
#include <stdexcept>

namespace skyprune::sim {

using render::VideoOptions;

/// The module could not be loaded, or it could not start (no EGL device, no H.264 encoder, a bad
/// camera name): the message says which and why.
class VideoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Loads libskyprune_video.so (SKYPRUNE_VIDEO_MODULE, else next to the executable, its parent
/// folder, or the build folder) and opens a sink. Throws VideoError.
std::unique_ptr<render::FrameSink> openVideo(const VideoOptions& o, double frame_rate_hz);

}  // namespace skyprune::sim
