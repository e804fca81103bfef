#include "render/video_writer.h"

#include <chrono>
#include <filesystem>
#include <system_error>

namespace skyprune::render {

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : path_(path), tmp_path_(path + ".tmp.mp4"), width_(width), height_(height) {
  if (width < 2 || height < 2 || width % 2 != 0 || height % 2 != 0) {
    // yuv420p halves the chroma planes: odd sizes cannot be encoded.
    throw RenderError(path + ": video size " + std::to_string(width) + "x" + std::to_string(height) +
                      " must be even and at least 2x2");
  }
  if (!(fps > 0)) throw RenderError(path + ": fps must be > 0");
  std::error_code ec;
  std::filesystem::remove(tmp_path_, ec);
  const int fourcc = cv::VideoWriter::fourcc('a', 'v', 'c', '1');
  if (!writer_.open(tmp_path_, cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height), true)) {
    throw RenderError(path + ": cannot open an H.264 (avc1) MP4 writer through OpenCV's FFmpeg backend; "
                      "check that the directory is writable and that OpenCV's videoio has FFmpeg with an "
                      "H.264 encoder (Debian: libopencv-videoio-dev, which brings libavcodec with libx264)");
  }
  encoder_ = std::thread([this] { encodeLoop(); });
}

VideoWriter::~VideoWriter() {
  stopEncoder();
  if (!closed_) writer_.release();
}

void VideoWriter::encodeLoop() {
  using Clock = std::chrono::steady_clock;
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and everything queued is written
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    changed_.notify_all();  // room for the producer
    const Clock::time_point t0 = Clock::now();
    bool failed = static_cast<bool>(error_);  // only this thread sets it: no lock to read it here
    if (!failed && job.finish) {
      try {
        job.finish(job.frame);
      } catch (...) {
        failed = true;
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = std::current_exception();
      }
    }
    const Clock::time_point t1 = Clock::now();
    if (!failed) writer_.write(job.frame);
    const Clock::time_point t2 = Clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    finish_s_ += std::chrono::duration<double>(t1 - t0).count();
    encode_s_ += std::chrono::duration<double>(t2 - t1).count();
  }
}

void VideoWriter::stopEncoder() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (encoder_.joinable()) encoder_.join();
}

void VideoWriter::write(const cv::Mat& bgr, Finish finish) {
  if (closed_) throw RenderError(path_ + ": write after close");
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (error_) std::rethrow_exception(error_);
  }
  if (bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_) {
    throw RenderError(path_ + ": frame must be " + std::to_string(width_) + "x" + std::to_string(height_) +
                      " CV_8UC3 BGR, got " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                      " type " + std::to_string(bgr.type()));
  }
  cv::Mat copy = bgr.clone();  // the caller reuses its buffer for the next frame
  {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point t0 = Clock::now();
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return queue_.size() < kQueueFrames; });
    wait_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
    queue_.push_back({std::move(copy), std::move(finish)});
  }
  changed_.notify_all();
  ++frames_;
}

void VideoWriter::close() {
  if (closed_) return;
  closed_ = true;
  stopEncoder();  // drains the queue first
  writer_.release();
  if (error_) std::rethrow_exception(error_);
  std::error_code ec;
  std::filesystem::rename(tmp_path_, path_, ec);
  if (ec) throw RenderError(path_ + ": cannot rename " + tmp_path_ + ": " + ec.message());
}

}  // namespace skyprune::render
