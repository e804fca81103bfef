// A run with a video: frames at whole multiples of the physics tick, the MP4 as the contract says,
// and a run without one never needs EGL.
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

using namespace skyprune::sim;

namespace {

std::string probe(const std::string& file) {
  const std::string cmd = "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                          "stream=codec_name,pix_fmt,width,height,nb_read_frames -of csv=p=0 '" + file + "' 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 256> buf{};
  while (pipe && fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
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
  v.fps = 30.0;  // 1000 Hz / 30 -> a frame every 33 ticks: frames at t = 0, 0.033, ..., 0.990
  o.video = v;
  const RunResult r = runScenario(s, o);
  EXPECT_EQ(r.video_frames, 31);
  EXPECT_EQ(probe(v.file.string()), "h264,160,96,yuv420p,31");
  EXPECT_FALSE(std::filesystem::exists(dir / "video.mp4.tmp.mp4"));
  std::filesystem::remove_all(dir);
}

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
