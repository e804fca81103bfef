// The kerf in the video of the paper cut: the frames at a quarter and at three quarters of the
// branch's diameter, rendered from the default camera with and without the kerf's object. Where the
// two differ is the kerf the viewer sees: dark, on the bark around the blade's plane, and more of it
// the deeper the cut.
#include "render/camera.h"
#include "render/renderer.h"
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

using namespace skyprune;
using namespace skyprune::sim;

namespace {

constexpr int kW = 1280, kH = 720;  // the default video size: the kerf must read there

bool isKerf(const render::MeshInstance& obj) { return obj.mesh_path.rfind(render::kKerfMeshPrefix, 0) == 0; }

struct KerfPixels {
  int changed = 0;          ///< pixels of the kerf's screen box that differ without it
  double mean_gray = 0;     ///< their mean grey level with the kerf
  double mean_gray_without = 0;
};

KerfPixels kerfPixels(render::Renderer& renderer, const render::Snapshot& snap) {
  render::Snapshot without = snap;
  std::erase_if(without.objects, isKerf);
  EXPECT_EQ(without.objects.size() + 1, snap.objects.size()) << "one kerf object";
  const auto kerf = std::find_if(snap.objects.begin(), snap.objects.end(), isKerf);
  const render::CameraPose cam = render::cameraFor("cut", snap);
  const cv::Mat with_kerf = renderer.render(snap, cam), no_kerf = renderer.render(without, cam);
  // The kerf's screen box: its slab's corners, [-1, 1]^2 x [-0.5, 0.5] in the mesh's frame.
  const Eigen::Matrix4d view = render::lookAt(cam.eye, cam.target, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix4d proj = render::perspective(cam.fov_y_rad, double(kW) / kH, 0.03, 500.0);
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 0.5 : -0.5);
    const Eigen::Vector2d p = render::projectToPixel(view, proj, kerf->pose_W * c, kW, kH);
    x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
  }
  const cv::Rect box = cv::Rect(cv::Point(int(std::floor(x0)) - 2, int(std::floor(y0)) - 2),
                                cv::Point(int(std::ceil(x1)) + 2, int(std::ceil(y1)) + 2)) &
                       cv::Rect(0, 0, kW, kH);
  EXPECT_FALSE(box.empty()) << "the kerf projects into the frame";
  cv::Mat diff, gray_with, gray_without;
  cv::absdiff(with_kerf, no_kerf, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  cv::cvtColor(with_kerf, gray_with, cv::COLOR_BGR2GRAY);
  cv::cvtColor(no_kerf, gray_without, cv::COLOR_BGR2GRAY);
  cv::Mat outside = diff > 0;
  outside(box).setTo(0);
  EXPECT_EQ(cv::countNonZero(outside), 0) << "the kerf changes nothing outside its box";
  const cv::Mat changed = diff(box) > 24;
  KerfPixels k;
  k.changed = cv::countNonZero(changed);
  if (k.changed > 0) {
    k.mean_gray = cv::mean(gray_with(box), changed)[0];
    k.mean_gray_without = cv::mean(gray_without(box), changed)[0];
  }
  return k;
}

}  // namespace

TEST(Kerf, ItsPixelsInTheDefaultViewGrowWithTheDepthOfTheCut) {
  const std::filesystem::path root = SKYPRUNE_SOURCE_DIR;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "skyprune_test_kerf";
  const Scenario scenario = loadScenario(root / "scenarios/paper_cut_45mm.yaml");
  std::vector<render::Snapshot> frames;
  RunOptions o;
  o.out_dir = dir;  // keeps the run's meshes for the renders here
  VideoOptions v;
  v.mp4 = false;  // the snapshots are what the test needs; the sink renders them small
  v.width = 64;
  v.height = 36;
  v.quality = "preview";
  o.video = v;
  o.on_frame = [&](const render::Snapshot& snap) { frames.push_back(snap); };
  std::vector<std::pair<double, double>> depth;  // (t, the engine's cut depth)
  o.on_sample = [&](const TelemetryRow& row) { depth.emplace_back(row.t_s, row.cut_depth_m); };
  runScenario(scenario, o);

  // The frame whose depth is nearest `fraction` of the branch's diameter at the cut (the kerf's
  // radius, which is the section's and 1 mm proud of it).
  const auto frameAt = [&](double fraction) {
    const render::Snapshot* best = nullptr;
    double best_err = std::numeric_limits<double>::infinity();
    for (const render::Snapshot& snap : frames) {
      const auto kerf = std::find_if(snap.objects.begin(), snap.objects.end(), isKerf);
      if (kerf == snap.objects.end()) continue;
      const double diameter_m = 2.0 * (kerf->pose_W.linear().col(0).norm() - 1e-3);
      const auto row = std::min_element(depth.begin(), depth.end(), [&](const auto& a, const auto& b) {
        return std::abs(a.first - snap.t_s) < std::abs(b.first - snap.t_s);
      });
      const double err = std::abs(row->second / diameter_m - fraction);
      if (err < best_err) best_err = err, best = &snap;
    }
    EXPECT_LT(best_err, 0.05) << "a frame near " << fraction << " of the diameter";
    return best;
  };
  const render::Snapshot* quarter = frameAt(0.25);
  const render::Snapshot* three_quarters = frameAt(0.75);
  ASSERT_NE(quarter, nullptr);
  ASSERT_NE(three_quarters, nullptr);

  render::Renderer renderer(kW, kH, 4, 0);  // no shadows: the kerf's own pixels only
  const KerfPixels a = kerfPixels(renderer, *quarter), b = kerfPixels(renderer, *three_quarters);
  std::filesystem::remove_all(dir);
  // It reads at a quarter depth already, and is dark against the bark it covers.
  EXPECT_GE(a.changed, 15) << "kerf pixels at 25 % depth";
  EXPECT_GT(2 * b.changed, 3 * a.changed) << "kerf pixels at 25 %: " << a.changed << ", at 75 %: " << b.changed;
  for (const KerfPixels* k : {&a, &b}) {
    EXPECT_LT(k->mean_gray, 0.6 * k->mean_gray_without) << "the kerf is darker than what it covers";
  }
  std::printf("kerf pixels at 1280x720 in the cut view: %d at 25 %% depth, %d at 75 %%\n", a.changed, b.changed);
}
