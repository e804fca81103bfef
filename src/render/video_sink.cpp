// The video module: renders, annotates and encodes the frames of a run (frame_sink.h).
#include "render/annotate.h"
#include "render/camera.h"
#include "render/frame_sink.h"
#include "render/png_writer.h"
#include "render/renderer.h"
#include "render/video_writer.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>

namespace skyprune::render {

namespace {

class VideoSink final : public FrameSink {
 public:
  VideoSink(const VideoOptions& o, double frame_rate_hz) : o_(o) {
    const auto& names = cameraNames();
    composite_ = o.camera == "composite";
    if (!composite_ && std::find(names.begin(), names.end(), o.camera) == names.end()) {
      std::string list;
      for (const auto& n : names) list += " " + n;
      throw std::invalid_argument("--camera " + o.camera + ": expected one of" + list + " composite");
    }
    if (composite_ && (o.width % 4 != 0 || o.height % 4 != 0)) {
      throw std::invalid_argument("--camera composite: expected a size whose sides divide by 4");
    }
    // The composite tiles chase, side and saw views at half size; the fourth quarter carries the HUD
    // and the strip charts (annotateComposite), so that nothing is drawn over the views.
    if (o.quality != "full" && o.quality != "preview") {
      throw std::invalid_argument("video quality " + o.quality + ": expected full or preview");
    }
    const bool full = o.quality == "full";
    const int msaa = full ? 4 : 0, shadow_px = full ? 2048 : 0;
    renderer_ = composite_ ? std::make_unique<Renderer>(o.width / 2, o.height / 2, msaa, shadow_px)
                           : std::make_unique<Renderer>(o.width, o.height, msaa, shadow_px);
    // The default camera carries an inset: the saw close up, so that the kerf reads, and after a
    // separation the falling piece until it lies still. Without shadows or multisampling: at 9 % of
    // the frame's pixels those passes would cost more than the view (with 4x multisampling the
    // default video took 23 % more CPU on llvmpipe; without, the same as with no inset).
    if (o.camera == "cut") {
      inset_rect_ = insetRect(o.width, o.height);
      inset_ = std::make_unique<Renderer>(inset_rect_.width, inset_rect_.height, 0, 0);
    }
    if (!o.file.empty()) {
      writer_ = std::make_unique<VideoWriter>(o.file.string(), o.width, o.height, frame_rate_hz,
                                              EncoderSettings{o.crf, o.preset});
    }
    if (!o.frames_dir.empty()) std::filesystem::create_directories(o.frames_dir);
  }

  void frame(const Snapshot& snapshot, const Overlay& overlay) override {
    // With an MP4 the frame is drawn into a buffer the encoder has finished with.
    cv::Mat image = writer_ ? writer_->frameBuffer() : cv::Mat();
    if (composite_) {
      image.create(o_.height, o_.width, CV_8UC3);
      image.setTo(cv::Scalar(40, 36, 32));
      const int w = o_.width / 2, h = o_.height / 2;
      renderer_->render(snapshot, cameraFor("chase", snapshot), tile_);
      tile_.copyTo(image(cv::Rect(0, 0, w, h)));
      renderer_->render(snapshot, cameraFor("side", snapshot), tile_);
      tile_.copyTo(image(cv::Rect(w, 0, w, h)));
      renderer_->render(snapshot, cameraFor("saw", snapshot), tile_);
      tile_.copyTo(image(cv::Rect(0, h, w, h)));
    } else {
      renderer_->render(snapshot, cameraFor(o_.camera, snapshot), image);
    }
    Overlay annotated = overlay;
    if (inset_) {
      const std::optional<Eigen::Vector3d> piece = followedPiece(snapshot);
      inset_->render(snapshot, piece ? pieceCamera(snapshot, *piece) : sawInsetCamera(snapshot), inset_image_);
      inset_image_.copyTo(image(inset_rect_));
      annotated.inset_label = piece ? "falling piece" : "saw close-up";
    }
    // Annotation and the PNG go with the frame to the encoder's thread, which does them while the
    // next frame renders; without an MP4 they are done here.
    VideoWriter::Finish finish = [frames_dir = o_.frames_dir, overlay = std::move(annotated), index = frames_, composite = composite_](cv::Mat& f) {
      if (composite) {
        annotateComposite(f, cv::Rect(f.cols / 2, f.rows / 2, f.cols / 2, f.rows / 2), overlay);
      } else {
        annotate(f, overlay);
      }
      if (frames_dir.empty()) return;
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06d.png", index);
      const std::filesystem::path tmp = frames_dir / (std::string(name) + ".tmp.png");
      writePng(tmp, f);
      std::filesystem::rename(tmp, frames_dir / name);
    };
    if (writer_) {
      writer_->write(std::move(image), std::move(finish));
    } else {
      finish(image);
    }
    ++frames_;
  }

  void close() override {
    if (writer_) writer_->close();
  }
  int frames() const override { return frames_; }

  /// The piece the inset follows: the one cut free that moved last, while it moves and for
  /// kRestSeconds after it came to rest (moved under 2 mm between frames); none otherwise.
  std::optional<Eigen::Vector3d> followedPiece(const Snapshot& snapshot) {
    constexpr double kRestSeconds = 1.0, kStill_m = 0.002;
    const std::vector<Eigen::Vector3d>& p = snapshot.free_pieces_W_m;
    moved_s_.resize(p.size(), snapshot.t_s);  // a new piece has just come free
    for (std::size_t i = 0; i < p.size() && i < last_piece_W_m_.size(); ++i) {
      if ((p[i] - last_piece_W_m_[i]).norm() > kStill_m) moved_s_[i] = snapshot.t_s;
    }
    last_piece_W_m_ = p;
    std::optional<std::size_t> best;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (snapshot.t_s - moved_s_[i] <= kRestSeconds && (!best || moved_s_[i] >= moved_s_[*best])) best = i;
    }
    if (!best) return std::nullopt;
    return p[*best];
  }
  std::string device() const override { return renderer_->description(); }

 private:
  VideoOptions o_;
  bool composite_ = false;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<VideoWriter> writer_;
  cv::Mat tile_;  ///< the composite's views, one after the other
  std::unique_ptr<Renderer> inset_;  ///< the default camera's inset view
  cv::Rect inset_rect_;
  cv::Mat inset_image_;
  std::vector<Eigen::Vector3d> last_piece_W_m_;  ///< the free pieces at the last frame
  std::vector<double> moved_s_;                 ///< when each last moved
  int frames_ = 0;
};

}  // namespace

}  // namespace skyprune::render

extern "C" skyprune::render::FrameSink* skyprune_create_frame_sink(const skyprune::render::VideoOptions* options,
                                                                   double frame_rate_hz, char* error,
                                                                   unsigned long error_len) {
  try {
    return new skyprune::render::VideoSink(*options, frame_rate_hz);
  } catch (const std::exception& e) {
    std::snprintf(error, error_len, "%s", e.what());
    return nullptr;
  }
}
