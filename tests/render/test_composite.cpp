// The composite video: the HUD and the strip charts in the fourth tile, each tile carrying its
// drawing, and nothing of them over the chase, side and saw views (a view tile holds exactly what the
// renderer draws for its camera).
#include "render/annotate.h"
#include "render/camera.h"
#include "render/renderer.h"
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

using namespace skyprune;
using namespace skyprune::sim;

TEST(Composite, HudAndChartsHaveTheirOwnTileAndLeaveTheViewsClear) {
  const std::filesystem::path root = SKYPRUNE_SOURCE_DIR;
  const auto dir = std::filesystem::temp_directory_path() / "skyprune_test_composite";
  std::filesystem::remove_all(dir);
  // Into the cut: the charts have history, the HUD a cut in progress.
  const Scenario s = loadScenario(root / "scenarios/paper_cut_45mm.yaml", {"duration_s=3.6"});
  RunOptions o;
  o.out_dir = dir / "run";
  VideoOptions v;
  v.mp4 = false;
  v.frames_dir = dir / "frames";
  v.camera = "composite";
  v.width = 640;
  v.height = 360;
  v.fps = 5;
  v.quality = "preview";  // deterministic without multisampling or shadows, and quick
  o.video = v;
  std::vector<render::Snapshot> snaps;
  o.on_frame = [&](const render::Snapshot& snap) { snaps.push_back(snap); };
  runScenario(s, o);
  ASSERT_GE(snaps.size(), 2u);
  const int index = static_cast<int>(snaps.size()) - 1;
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", index);
  const cv::Mat frame = cv::imread((v.frames_dir / name).string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(frame.empty()) << name;
  ASSERT_EQ(frame.size(), cv::Size(640, 360));

  // The three views: each tile is the renderer's frame for its camera, pixel for pixel.
  const int w = 320, h = 180;
  render::Renderer renderer(w, h, 0, 0);
  const std::vector<std::pair<std::string, cv::Rect>> views{
      {"chase", {0, 0, w, h}}, {"side", {w, 0, w, h}}, {"saw", {0, h, w, h}}};
  for (const auto& [camera, tile] : views) {
    const cv::Mat expected = renderer.render(snaps.back(), render::cameraFor(camera, snaps.back()));
    cv::Mat diff;
    cv::absdiff(frame(tile), expected, diff);
    cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
    EXPECT_EQ(cv::countNonZero(diff > 0), 0) << camera << ": the tile carries HUD or chart pixels";
  }

  // The HUD's and the charts' tiles in the fourth quadrant: each holds drawing (text and traces
  // brighter than the tile's dark background) over much of it.
  const render::CompositeLayout L = render::compositeLayout({w, h, w, h});
  ASSERT_EQ(L.chart.size(), 4u);
  const auto drawn = [&](const cv::Rect& r) {
    cv::Mat gray;
    cv::cvtColor(frame(r), gray, cv::COLOR_BGR2GRAY);
    return cv::countNonZero(gray > 110);
  };
  EXPECT_FALSE(L.hud.empty());
  EXPECT_TRUE((L.hud & L.charts).empty()) << "the HUD and the charts do not overlap";
  EXPECT_GT(drawn(L.hud), 400) << "HUD text";
  for (const cv::Rect& c : L.chart) {
    EXPECT_EQ(c & L.charts, c) << "a chart inside the chart tile";
    EXPECT_GT(drawn(c), 100) << "a chart's title, axes and traces in " << c;
  }
  std::filesystem::remove_all(dir);
}
