// H.264 MP4 output of rendered frames through OpenCV's FFmpeg backend.
// Frames go to PATH.tmp.mp4 and are renamed to PATH by close(): a killed run leaves no file at PATH
// that looks complete.
//
// Encoding runs on a thread of its own, up to kQueueFrames frames behind write(): the caller renders
// the next frame while this thread finishes the last one (an optional step given with the frame,
// such as drawing the annotation) and compresses it. Both are CPU-bound on a machine without a GPU,
// and they overlap where one of them waits. Frames are finished and encoded in the order written,
// so the file does not depend on the timing.
#pragma once

#include "render/render_error.h"

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace skyprune::render {

class VideoWriter {
 public:
  static constexpr std::size_t kQueueFrames = 2;

  /// Opens the encoder (fourcc avc1, CAP_FFMPEG). width, height in pixels; fps > 0.
  /// Throws RenderError if OpenCV has no FFmpeg H.264 encoder or the file cannot be created.
  VideoWriter(const std::string& path, int width, int height, double fps);
  /// Without close(), the encoder stops after the frames already queued and the temporary file is
  /// left under its temporary name (never renamed).
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Run on the encoder thread on each frame before it is encoded (it may draw on it).
  using Finish = std::function<void(cv::Mat& bgr)>;

  /// Queues one frame (copied): CV_8UC3 BGR of exactly width x height, and what to do to it before
  /// encoding. Waits while kQueueFrames are queued. Throws RenderError for a wrong frame or after
  /// close(), and rethrows what a Finish of an earlier frame threw (no frame is encoded after it).
  void write(const cv::Mat& bgr, Finish finish = {});
  /// Encodes what is queued, finishes the file and renames it to the final path. Idempotent.
  /// Throws RenderError if the rename fails, or what a Finish threw (then the file keeps its
  /// temporary name).
  void close();
  int frames() const { return frames_; }
  const std::string& path() const { return path_; }
  /// Wall time the encoder thread spent in the Finish steps and in OpenCV's write (colour conversion
  /// + H.264), and the time write() waited for room in the queue; for benchmarks. Read after close().
  double finishSeconds() const { return finish_s_; }
  double encodeSeconds() const { return encode_s_; }
  double waitSeconds() const { return wait_s_; }

 private:
  void encodeLoop();
  void stopEncoder();

  std::string path_, tmp_path_;
  int width_, height_;
  int frames_ = 0;
  bool closed_ = false;
  cv::VideoWriter writer_;

  std::mutex mutex_;
  std::condition_variable changed_;
  struct Job {
    cv::Mat frame;
    Finish finish;
  };
  std::deque<Job> queue_;
  bool stopping_ = false;
  std::exception_ptr error_;  ///< the first Finish that threw; later frames are dropped
  double finish_s_ = 0.0, encode_s_ = 0.0, wait_s_ = 0.0;
  std::thread encoder_;
};

}  // namespace skyprune::render
