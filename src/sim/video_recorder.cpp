#include "sim/video_recorder.h"

#include "render/camera.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace skyprune::sim {

VideoRecorder::VideoRecorder(const VideoOptions& o, double frame_rate_hz) : o_(o) {
  const auto& names = render::cameraNames();
  if (std::find(names.begin(), names.end(), o.camera) == names.end()) {
    std::string list;
    for (const auto& n : names) list += " " + n;
    throw std::invalid_argument("--camera " + o.camera + ": expected one of" + list);
  }
  renderer_ = std::make_unique<render::Renderer>(o.width, o.height);
  if (!o.file.empty()) writer_ = std::make_unique<render::VideoWriter>(o.file.string(), o.width, o.height, frame_rate_hz);
  if (!o.frames_dir.empty()) std::filesystem::create_directories(o.frames_dir);
}

void VideoRecorder::frame(const render::Snapshot& snapshot, const render::Overlay& overlay) {
  cv::Mat image = renderer_->render(snapshot, render::cameraFor(o_.camera, snapshot));
  render::annotate(image, overlay);
  if (writer_) writer_->write(image);
  if (!o_.frames_dir.empty()) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", frames_);
    const std::filesystem::path final_path = o_.frames_dir / name;
    const std::filesystem::path tmp = o_.frames_dir / (std::string(name) + ".tmp.png");
    if (!cv::imwrite(tmp.string(), image)) throw std::runtime_error(tmp.string() + ": cannot write frame");
    std::filesystem::rename(tmp, final_path);
  }
  ++frames_;
}

void VideoRecorder::close() {
  if (writer_) writer_->close();
}

}  // namespace skyprune::sim
