// A run with a video: a frame at the tick nearest each k / fps, the MP4 as the contract says (exact
// rate, H.264 High yuv420p, index first), and a run without one never needs EGL.
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

using namespace skyprune::sim;

namespace {

std::string shell(const std::string& cmd) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 256> buf{};
  while (pipe && fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

std::string probe(const std::string& file) {
  return shell("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
               "stream=codec_name,pix_fmt,width,height,nb_read_frames -of csv=p=0 '" + file + "' 2>&1");
}

/// One ffprobe field of the video stream (e.g. "r_frame_rate").
std::string streamField(const std::string& file, const std::string& field) {
  return shell("ffprobe -v error -select_streams v:0 -show_entries stream=" + field +
               " -of default=noprint_wrappers=1:nokey=1 '" + file + "' 2>&1");
}

/// The MP4's top-level boxes in file order ("ftyp", "moov", "mdat", ...).
std::vector<std::string> topLevelBoxes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const auto end = static_cast<std::uint64_t>(std::filesystem::file_size(file));
  std::vector<std::string> boxes;
  std::uint64_t at = 0;
  while (at + 8 <= end) {
    unsigned char h[16] = {0};
    in.seekg(static_cast<std::streamoff>(at));
    in.read(reinterpret_cast<char*>(h), 8);
    std::uint64_t size = (std::uint64_t{h[0]} << 24) | (std::uint64_t{h[1]} << 16) | (std::uint64_t{h[2]} << 8) | h[3];
    boxes.emplace_back(reinterpret_cast<const char*>(h + 4), 4);
    if (size == 1) {  // a 64-bit size follows the type
      in.read(reinterpret_cast<char*>(h + 8), 8);
      size = 0;
      for (int i = 8; i < 16; ++i) size = (size << 8) | h[i];
    } else if (size == 0) {  // to the end of the file
      size = end - at;
    }
    if (size < 8) break;
    at += size;
  }
  return boxes;
}

}  // namespace

TEST(RunVideoTest, TheCutRunWritesAnH264VideoWithAFrameEveryThirtiethOfASecond) {
  const std::filesystem::path root = SKYPRUNE_SOURCE_DIR;
  const auto dir = std::filesystem::temp_directory_path() / "skyprune_test_run_video";
  std::filesystem::remove_all(dir);
  const Scenario s = loadScenario(root / "scenarios/paper_cut_45mm.yaml", {"duration_s=1.0"});
  RunOptions o;
  o.out_dir = dir;
  VideoOptions v;
  v.file = dir / "video.mp4";
  v.width = 160;
  v.height = 96;
  v.fps = 30.0;  // frame k at tick llround(k * 1000 / 30): t = 0, 0.033, 0.067, ..., 0.967
  o.video = v;
  const RunResult r = runScenario(s, o);
  EXPECT_EQ(r.video_frames, 30);
  EXPECT_EQ(probe(v.file.string()), "h264,160,96,yuv420p,30");
  EXPECT_FALSE(std::filesystem::exists(dir / "video.mp4.tmp.mp4"));
  std::filesystem::remove_all(dir);
}

class RunVideoRateTest : public ::testing::TestWithParam<int> {};

TEST_P(RunVideoRateTest, TheFileHasExactlyTheAskedRateAndLastsTheSimulatedTimeWithItsIndexFirst) {
  const int fps = GetParam();
  const std::filesystem::path root = SKYPRUNE_SOURCE_DIR;
  const auto dir = std::filesystem::temp_directory_path() / ("skyprune_test_video_rate_" + std::to_string(fps));
  std::filesystem::remove_all(dir);
  const Scenario s = loadScenario(root / "scenarios/paper_cut_45mm.yaml", {"duration_s=1.2"});
  RunOptions o;
  o.out_dir = dir;
  VideoOptions v;
  v.file = dir / "video.mp4";
  v.width = 160;
  v.height = 96;
  v.fps = fps;
  v.quality = "preview";
  std::vector<double> frame_t;
  o.on_frame = [&](const skyprune::render::Snapshot& snap) { frame_t.push_back(snap.t_s); };
  o.video = v;
  const RunResult r = runScenario(s, o);
  const std::string file = v.file.string();
  const std::string rate = std::to_string(fps) + "/1";
  EXPECT_EQ(streamField(file, "r_frame_rate"), rate);
  EXPECT_EQ(streamField(file, "avg_frame_rate"), rate);
  EXPECT_EQ(streamField(file, "codec_name"), "h264");
  EXPECT_EQ(streamField(file, "profile"), "High");
  EXPECT_EQ(streamField(file, "pix_fmt"), "yuv420p");
  const double duration_s = std::stod(streamField(file, "duration"));
  EXPECT_NEAR(duration_s, r.sim_time_s, 1.0 / fps + 1e-6) << "the video lasts the simulated time";
  EXPECT_EQ(r.video_frames, static_cast<int>(std::lround(r.sim_time_s * fps)));
  // Frame k shows the tick nearest k / fps.
  ASSERT_EQ(frame_t.size(), static_cast<std::size_t>(r.video_frames));
  for (std::size_t k = 0; k < frame_t.size(); ++k) {
    EXPECT_NEAR(frame_t[k], static_cast<double>(k) / fps, 0.5 / s.physics.rate_hz + 1e-9) << "frame " << k;
  }
  const std::vector<std::string> boxes = topLevelBoxes(v.file);
  const auto moov = std::find(boxes.begin(), boxes.end(), "moov"), mdat = std::find(boxes.begin(), boxes.end(), "mdat");
  ASSERT_NE(moov, boxes.end());
  ASSERT_NE(mdat, boxes.end());
  EXPECT_LT(moov - boxes.begin(), mdat - boxes.begin()) << "faststart: the index before the media data";
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Rates, RunVideoRateTest, ::testing::Values(25, 30, 60));

TEST(RunVideoTest, WithoutAVideoNothingTouchesEgl) {
  // A device index that does not exist makes any EGL start fail: a plain run must not care.
  ::setenv("SKYPRUNE_EGL_DEVICE", "999", 1);
  const std::filesystem::path root = SKYPRUNE_SOURCE_DIR;
  const Scenario s = loadScenario(root / "scenarios/paper_step.yaml", {"duration_s=0.2"});
  EXPECT_NO_THROW(runScenario(s));
  ::unsetenv("SKYPRUNE_EGL_DEVICE");
}

TEST(RunVideoTest, PropellersTurnByTheIntegralOfTheSimulatedRotorSpeeds) {
  // Between two frames each propeller turns, about z_B, by spin_i * integral of w_i dt. The rows
  // give w at the 500 Hz control ticks; the sim integrates it at 1 kHz. At 25 fps a frame spans 20
  // whole control ticks, and holding w over 2 ms of a 40 ms first-order lag in hover is off by
  // well under 0.05 rad per frame (a wrong sign or rate would be off by ~10 rad).
  const std::filesystem::path root = SKYPRUNE_SOURCE_DIR;
  const Scenario s = loadScenario(root / "scenarios/paper_cut_45mm.yaml", {"duration_s=0.5"});
  RunOptions o;
  VideoOptions v;
  v.width = 64;
  v.height = 36;
  v.fps = 25.0;
  o.video = v;
  std::vector<std::pair<double, std::array<double, 4>>> angles;  // (t, propeller angle in B)
  o.on_frame = [&](const skyprune::render::Snapshot& snap) {
    Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
    std::array<double, 4> a{};
    int k = 0;
    for (const auto& obj : snap.objects) {
      if (obj.mesh_path == s.robot.mesh && obj.part == "hull") R_WB = obj.pose_W.linear();
      if (obj.mesh_path == s.robot.propeller_mesh && obj.part == "propeller" && k < 4) {
        const Eigen::Matrix3d R_BP = R_WB.transpose() * obj.pose_W.linear();
        a[static_cast<std::size_t>(k++)] = std::atan2(R_BP(1, 0), R_BP(0, 0));
      }
    }
    ASSERT_EQ(k, 4) << "four propellers in every frame";
    angles.emplace_back(snap.t_s, a);
  };
  std::vector<std::pair<double, Eigen::Vector4d>> speeds;
  o.on_sample = [&](const TelemetryRow& row) { speeds.emplace_back(row.t_s, row.rotor_radps); };
  runScenario(s, o);
  ASSERT_GE(angles.size(), 10u);
  const double dt_ctrl = 1.0 / s.controller.rate_hz;
  const std::array<double, 4> spin{+1.0, -1.0, +1.0, -1.0};
  for (std::size_t f = 1; f < angles.size(); ++f) {
    for (std::size_t i = 0; i < 4; ++i) {
      double expected = 0.0;
      for (const auto& [t, w] : speeds) {
        // A row holds the speed the tick starts from, i.e. the one the previous tick ended with and
        // turned the propeller by: the rows after the earlier frame up to the later one.
        if (t > angles[f - 1].first + 1e-9 && t < angles[f].first + 1e-9) expected += spin[i] * w[static_cast<Eigen::Index>(i)] * dt_ctrl;
      }
      const double moved = std::remainder(angles[f].second[i] - angles[f - 1].second[i], 2.0 * M_PI);
      EXPECT_NEAR(moved, std::remainder(expected, 2.0 * M_PI), 0.05) << "rotor " << i + 1 << " frame " << f;
      EXPECT_GT(std::abs(expected), 5.0) << "a hovering rotor turns ~16 rad between frames";
    }
  }
}

TEST(RunVideoTest, PreviewQualityDropsShadowsAndAnUnknownQualityIsNamed) {
  // The same first frame at both qualities: where the full frame is much darker than the preview is
  // the robot's shadow on the ground (full only); the other way round only multisampled edges differ.
  const std::filesystem::path root = SKYPRUNE_SOURCE_DIR;
  const auto dir = std::filesystem::temp_directory_path() / "skyprune_test_video_quality";
  std::filesystem::remove_all(dir);
  const Scenario s = loadScenario(root / "scenarios/takeoff_hover.yaml", {"duration_s=0.02"});
  std::array<cv::Mat, 2> gray;
  for (int q = 0; q < 2; ++q) {
    RunOptions o;
    VideoOptions v;
    v.mp4 = false;
    v.frames_dir = dir / (q == 0 ? "full" : "preview");
    v.width = 640;
    v.height = 360;
    v.quality = q == 0 ? "full" : "preview";
    o.video = v;
    runScenario(s, o);
    const cv::Mat f = cv::imread((v.frames_dir / "frame_000000.png").string());
    ASSERT_FALSE(f.empty());
    cv::cvtColor(f, gray[static_cast<std::size_t>(q)], cv::COLOR_BGR2GRAY);
  }
  cv::Mat full_darker, preview_darker;
  cv::subtract(gray[1], gray[0], full_darker);
  cv::subtract(gray[0], gray[1], preview_darker);
  const int shadow_px = cv::countNonZero(full_darker > 25), edge_px = cv::countNonZero(preview_darker > 25);
  EXPECT_GT(shadow_px, 1000) << "the full frame has a shadow the preview has not";
  EXPECT_GT(shadow_px, 4 * edge_px);
  RunOptions o;
  VideoOptions v;
  v.mp4 = false;
  v.frames_dir = dir / "bad";
  v.quality = "draft";
  o.video = v;
  try {
    runScenario(s, o);
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("draft"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}
