// A run with a video: frames at whole multiples of the physics tick, the MP4 as the contract says,
// and a run without one never needs EGL.
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>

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
