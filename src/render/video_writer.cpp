#include "render/video_writer.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libavutil/rational.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <system_error>

namespace skyprune::render {

namespace {

std::string avError(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

}  // namespace

/// The muxer, the encoder and the BGR -> YUV converter of one file. Used by one thread at a time
/// (the constructor's, then the encoder thread's).
struct VideoWriter::Codec {
  std::string path;  ///< the final name, for messages
  AVFormatContext* fmt = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* stream = nullptr;
  SwsContext* sws = nullptr;
  AVFrame* yuv = nullptr;
  AVPacket* pkt = nullptr;
  std::int64_t next_pts = 0;
  bool header_written = false;

  Codec(const std::string& final_path, const std::string& file, int width, int height, double fps,
        const EncoderSettings& s)
      : path(final_path) {
    if (s.crf < 0 || s.crf > 51) throw RenderError(path + ": crf " + std::to_string(s.crf) + ": expected 0 to 51");
    if (s.preset == "ultrafast") throw RenderError(path + ": preset ultrafast cannot give H.264 High; use superfast or slower");
    av_log_set_level(AV_LOG_ERROR);  // x264's banner and statistics are no news on a run's console
    const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
    if (codec == nullptr) {
      throw RenderError(path + ": libavcodec has no libx264 encoder (Debian: libavcodec59 brings it)");
    }
    check(avformat_alloc_output_context2(&fmt, nullptr, "mp4", file.c_str()), "cannot set up an MP4 muxer");
    stream = avformat_new_stream(fmt, nullptr);
    enc = avcodec_alloc_context3(codec);
    if (stream == nullptr || enc == nullptr) throw RenderError(path + ": out of memory opening the encoder");
    // A whole-number rate exactly; any other as the nearest fraction (29.97 -> 30000/1001).
    const AVRational rate = std::abs(fps - std::round(fps)) < 1e-9 ? AVRational{static_cast<int>(std::lround(fps)), 1}
                                                                   : av_d2q(fps, 1001 * 1000);
    enc->width = width;
    enc->height = height;
    enc->pix_fmt = AV_PIX_FMT_YUV420P;
    enc->time_base = av_inv_q(rate);
    enc->framerate = rate;
    enc->gop_size = std::max(1, static_cast<int>(std::lround(2.0 * fps)));  // a keyframe every 2 s: seekable
    // One encoder thread: its own thread already runs beside the renderer, x264's frame threads
    // would each hold frames (22 MB more at 720p on 2 cores, more on more), and the bytes of the
    // file then do not depend on the machine's core count.
    enc->thread_count = 1;
    enc->color_range = AVCOL_RANGE_MPEG;
    enc->colorspace = AVCOL_SPC_BT709;
    enc->color_primaries = AVCOL_PRI_BT709;
    enc->color_trc = AVCOL_TRC_BT709;
    if (fmt->oformat->flags & AVFMT_GLOBALHEADER) enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    AVDictionary* opts = nullptr;
    av_dict_set(&opts, "preset", s.preset.c_str(), 0);
    av_dict_set(&opts, "profile", "high", 0);
    // Memory: x264's look-ahead and B-frames hold whole frames (about 3 MB each at 720p with its
    // padding and half-size planes). 5 frames of look-ahead and one B-frame keep the macroblock tree
    // (the file is 4 % larger than with the preset's 10 and 3 on the paper cut) at 50 MB less
    // resident memory than the preset's own.
    av_dict_set(&opts, "x264-params", "rc-lookahead=5:bframes=1:sync-lookahead=0", 0);
    av_dict_set(&opts, "crf", std::to_string(s.crf).c_str(), 0);
    const int opened = avcodec_open2(enc, codec, &opts);
    av_dict_free(&opts);
    check(opened, "cannot open libx264 (preset " + s.preset + ", crf " + std::to_string(s.crf) + ")");
    check(avcodec_parameters_from_context(stream->codecpar, enc), "cannot set the stream's parameters");
    stream->time_base = enc->time_base;
    stream->avg_frame_rate = rate;
    stream->r_frame_rate = rate;
    check(avio_open(&fmt->pb, file.c_str(), AVIO_FLAG_WRITE), "cannot create " + file);
    AVDictionary* mux = nullptr;
    av_dict_set(&mux, "movflags", "+faststart", 0);
    const int header = avformat_write_header(fmt, &mux);
    av_dict_free(&mux);
    check(header, "cannot write the MP4 header");
    header_written = true;
    sws = sws_getContext(width, height, AV_PIX_FMT_BGR24, width, height, AV_PIX_FMT_YUV420P, SWS_BILINEAR, nullptr,
                         nullptr, nullptr);
    yuv = av_frame_alloc();
    pkt = av_packet_alloc();
    if (sws == nullptr || yuv == nullptr || pkt == nullptr) throw RenderError(path + ": cannot set up the converter");
    // BGR (full range) to BT.709 limited-range YUV, as the stream says.
    const int* bt709 = sws_getCoefficients(SWS_CS_ITU709);
    sws_setColorspaceDetails(sws, sws_getCoefficients(SWS_CS_DEFAULT), 1, bt709, 0, 0, 1 << 16, 1 << 16);
    yuv->format = AV_PIX_FMT_YUV420P;
    yuv->width = width;
    yuv->height = height;
    check(av_frame_get_buffer(yuv, 0), "cannot allocate a frame");
  }

  ~Codec() {
    sws_freeContext(sws);
    av_frame_free(&yuv);
    av_packet_free(&pkt);
    avcodec_free_context(&enc);
    if (fmt != nullptr) {
      if (fmt->pb != nullptr) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
    }
  }
  Codec(const Codec&) = delete;
  Codec& operator=(const Codec&) = delete;

  void check(int code, const std::string& what) const {
    if (code < 0) throw RenderError(path + ": " + what + ": " + avError(code));
  }

  /// Sends one frame (nullptr: the end) and writes the packets the encoder has ready.
  void send(const AVFrame* frame) {
    check(avcodec_send_frame(enc, frame), "encoding failed");
    for (;;) {
      const int r = avcodec_receive_packet(enc, pkt);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
      check(r, "encoding failed");
      av_packet_rescale_ts(pkt, enc->time_base, stream->time_base);
      pkt->stream_index = stream->index;
      check(av_interleaved_write_frame(fmt, pkt), "cannot write to the file");
    }
  }

  void encode(const cv::Mat& bgr) {
    check(av_frame_make_writable(yuv), "cannot reuse the frame");
    const std::uint8_t* src[1] = {bgr.data};
    const int src_stride[1] = {static_cast<int>(bgr.step[0])};
    sws_scale(sws, src, src_stride, 0, bgr.rows, yuv->data, yuv->linesize);
    yuv->pts = next_pts++;
    send(yuv);
  }

  /// Drains the encoder and writes the index (moved to the front: faststart).
  void finish() {
    send(nullptr);
    check(av_write_trailer(fmt), "cannot finish the MP4");
    check(avio_closep(&fmt->pb), "cannot close the file");
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps, const EncoderSettings& settings)
    : path_(path), tmp_path_(path + ".tmp.mp4"), width_(width), height_(height) {
  if (width < 2 || height < 2 || width % 2 != 0 || height % 2 != 0) {
    // yuv420p halves the chroma planes: odd sizes cannot be encoded.
    throw RenderError(path + ": video size " + std::to_string(width) + "x" + std::to_string(height) +
                      " must be even and at least 2x2");
  }
  if (!(fps > 0)) throw RenderError(path + ": fps must be > 0");
  std::error_code ec;
  std::filesystem::remove(tmp_path_, ec);
  codec_ = std::make_unique<Codec>(path, tmp_path_, width, height, fps, settings);
  encoder_ = std::thread([this] { encodeLoop(); });
}

VideoWriter::~VideoWriter() {
  stopEncoder();
  if (!finished_) {
    // Never closed, or its close failed: no partial MP4 stays behind.
    codec_.reset();
    std::error_code ignored;
    std::filesystem::remove(tmp_path_, ignored);
  }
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
    if (!failed) {
      try {
        codec_->encode(job.frame);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = std::current_exception();
      }
    }
    const Clock::time_point t2 = Clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    if (spare_.size() < kQueueFrames + 2 && job.frame.u != nullptr && job.frame.u->refcount == 1) {
      spare_.push_back(std::move(job.frame));  // nobody else holds its pixels: reusable
    }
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
  cv::Mat copy = frameBuffer();  // the caller reuses its buffer for the next frame
  if (bgr.type() == CV_8UC3 && bgr.cols == width_ && bgr.rows == height_) {
    bgr.copyTo(copy);
  } else {
    copy = bgr;  // write() below names what is wrong with it
  }
  write(std::move(copy), std::move(finish));
}

cv::Mat VideoWriter::frameBuffer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!spare_.empty()) {
      cv::Mat m = std::move(spare_.back());
      spare_.pop_back();
      return m;
    }
  }
  return cv::Mat(height_, width_, CV_8UC3);
}

void VideoWriter::write(cv::Mat&& bgr, Finish finish) {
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
  cv::Mat frame = std::move(bgr);
  {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point t0 = Clock::now();
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return queue_.size() < kQueueFrames; });
    wait_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
    queue_.push_back({std::move(frame), std::move(finish)});
  }
  changed_.notify_all();
  ++frames_;
}

void VideoWriter::close() {
  if (closed_) return;
  closed_ = true;
  stopEncoder();  // drains the queue first
  if (error_) std::rethrow_exception(error_);
  codec_->finish();
  std::error_code ec;
  std::filesystem::rename(tmp_path_, path_, ec);
  if (ec) throw RenderError(path_ + ": cannot rename " + tmp_path_ + ": " + ec.message());
  finished_ = true;
}

}  // namespace skyprune::render
