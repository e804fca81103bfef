#include "render/video_writer.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <vector>

#include <unistd.h>

using namespace skyprune::render;
namespace fs = std::filesystem;

namespace {

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  std::array<char, 256> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
  pclose(p);
  return out;
}

}  // namespace

TEST(VideoWriter, WritesH264Yuv420pWithEveryFrameAndRenamesOnClose) {
  const fs::path dir = fs::temp_directory_path() / ("skyprune_video_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "clip.mp4").string();
  constexpr int kFrames = 12, kW = 160, kH = 90;
  {
    VideoWriter w(path, kW, kH, 30.0);
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat f(kH, kW, CV_8UC3, cv::Scalar(40, 80, 120));
      cv::circle(f, {10 + 10 * i, 45}, 8, cv::Scalar(255, 255, 255), cv::FILLED);
      w.write(f);
    }
    EXPECT_EQ(w.frames(), kFrames);
    EXPECT_FALSE(fs::exists(path)) << "the final name must appear only on close";
    EXPECT_TRUE(fs::exists(path + ".tmp.mp4"));
    EXPECT_THROW(w.write(cv::Mat(kH + 2, kW, CV_8UC3)), RenderError);
    w.close();
  }
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp.mp4"));
  const std::string out = run("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                              "stream=codec_name,pix_fmt,width,height,nb_read_frames -of csv=p=0 '" + path + "'");
  std::set<std::string> fields;
  std::stringstream ss(out);
  for (std::string f; std::getline(ss, f, ',');) {
    while (!f.empty() && (f.back() == '\n' || f.back() == '\r')) f.pop_back();
    fields.insert(f);
  }
  const std::vector<std::string> wanted{"h264", "yuv420p", std::to_string(kW), std::to_string(kH),
                                       std::to_string(kFrames)};
  for (const std::string& want : wanted) {
    EXPECT_TRUE(fields.count(want)) << "ffprobe said '" << out << "', expected a field " << want;
  }
  fs::remove_all(dir);
}

TEST(VideoWriter, OddSizeAndBadDirectoryAreClearErrors) {
  EXPECT_THROW(VideoWriter("odd.mp4", 161, 90, 30), RenderError);
  try {
    VideoWriter w("/nonexistent/dir/clip.mp4", 160, 90, 30);
    FAIL() << "expected RenderError";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/clip.mp4"), std::string::npos) << e.what();
  }
}

TEST(VideoWriter, FinishRunsOnEveryFrameInOrderAndItsErrorReachesTheCaller) {
  const fs::path dir = fs::temp_directory_path() / ("skyprune_video_finish_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    VideoWriter w((dir / "ok.mp4").string(), 64, 48, 30.0);
    std::vector<int> seen;  // written by the encoder thread, read after close() joined it
    for (int i = 0; i < 12; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(i, i, i)), [&seen, i](cv::Mat&) { seen.push_back(i); });
    w.close();
    ASSERT_EQ(seen.size(), 12u);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(seen[static_cast<std::size_t>(i)], i);
    EXPECT_TRUE(fs::exists(dir / "ok.mp4"));
  }
  {
    VideoWriter w((dir / "bad.mp4").string(), 64, 48, 30.0);
    w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 0)), [](cv::Mat&) { throw std::runtime_error("frame 0: disk full"); });
    // The error surfaces at a later write or at close, and the file never gets its final name.
    bool thrown = false;
    try {
      for (int i = 0; i < 50; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 0)));
      w.close();
    } catch (const std::runtime_error& e) {
      thrown = true;
      EXPECT_NE(std::string(e.what()).find("disk full"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(thrown);
    EXPECT_FALSE(fs::exists(dir / "bad.mp4"));
  }
  fs::remove_all(dir);
}

TEST(VideoWriter, FrameBuffersAreRecycledAndEachFrameKeepsItsOwnPixels) {
  // A video draws each frame into frameBuffer() and hands it over: a handful of buffers go round,
  // and every frame reaches the encoder with the pixels drawn into it, whatever buffer it was.
  const fs::path dir = fs::temp_directory_path() / ("skyprune_video_recycle_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  constexpr int kFrames = 40;
  std::set<const unsigned char*> buffers;
  std::vector<double> seen_mean;  // written by the encoder thread, read after close() joined it
  cv::Mat kept;
  {
    VideoWriter w((dir / "recycle.mp4").string(), 64, 48, 30.0);
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat f = w.frameBuffer();
      ASSERT_EQ(f.rows, 48);
      ASSERT_EQ(f.cols, 64);
      ASSERT_EQ(f.type(), CV_8UC3);
      buffers.insert(f.data);
      f.setTo(cv::Scalar(5 * i, 5 * i, 5 * i));
      if (i == 3) kept = f;  // the caller still holds this one: it must not come back
      w.write(std::move(f), [&seen_mean](cv::Mat& m) { seen_mean.push_back(cv::mean(m)[0]); });
    }
    w.close();
  }
  ASSERT_EQ(seen_mean.size(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) EXPECT_DOUBLE_EQ(seen_mean[static_cast<std::size_t>(i)], 5.0 * i) << "frame " << i;
  // At most kQueueFrames queued, one being encoded, one being drawn, plus the one kept.
  EXPECT_LE(buffers.size(), VideoWriter::kQueueFrames + 3);
  EXPECT_DOUBLE_EQ(cv::mean(kept)[0], 15.0) << "a buffer the caller kept was drawn over";
  fs::remove_all(dir);
}
