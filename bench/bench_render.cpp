// Rendering throughput on this machine: frames rendered, read back, annotated and encoded per
// wall-clock second, with the split between the four. Usage: bench_render [WIDTHxHEIGHT] [FRAMES]
// [MSAA] [SHADOW_MAP_PX] (default 1280x720, 60, 4, 2048). The scene is the paper cut's: airframe by parts, blade, tree, branch.
// Prints a report and exits 0; targets are reported, not asserted.
#include "physics/frames.h"
#include "physics/mesh_loader.h"
#include "physics/procedural_mesh.h"
#include "render/annotate.h"
#include "render/camera.h"
#include "render/renderer.h"
#include "render/video_writer.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

using namespace skyprune;
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

int main(int argc, char** argv) {
  int width = 1280, height = 720, frames = 60;
  if (argc > 1 && std::sscanf(argv[1], "%dx%d", &width, &height) != 2) {
    std::fprintf(stderr, "usage: %s [WIDTHxHEIGHT] [FRAMES]\n", argv[0]);
    return 2;
  }
  if (argc > 2) frames = std::atoi(argv[2]);
  const std::string root = SKYPRUNE_SOURCE_DIR;
  const auto dir = std::filesystem::temp_directory_path() / ("skyprune_bench_render_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string branch = (dir / "branch.obj").string(), tree = (dir / "tree.obj").string();
  physics::writeObj(branch, {physics::frustumMesh("branch", {0, 0, 0}, {0, 0, 3.3}, 0.0225, 0.0075, 20)}, "bench");
  physics::writeObj(tree, {physics::frustumMesh("trunk", {2.3, 0, 0}, {2.3, 0, 3.5}, 0.15, 0.1, 20)}, "bench");

  const int msaa = argc > 3 ? std::atoi(argv[3]) : 4, shadow = argc > 4 ? std::atoi(argv[4]) : 2048;
  render::Renderer renderer(width, height, msaa, shadow);
  render::VideoWriter writer((dir / "bench.mp4").string(), width, height, 30.0);
  const std::string airframe = root + "/assets/meshes/airframe.obj";
  std::vector<std::string> airframe_parts;
  for (const auto& part : physics::loadMeshFile(airframe)) airframe_parts.push_back(part.name);
  double draw_s = 0, read_s = 0, annotate_s = 0;
  const auto start = Clock::now();
  for (int i = 0; i < frames; ++i) {
    const double t = i / 30.0;
    render::Snapshot snap;
    snap.t_s = t;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.8 + 0.03 * t, 0.0, 2.6);
    T.linear() = quaternionFromEulerZyx({0.01 * std::sin(t), 0.01 * std::cos(t), 0.0}).toRotationMatrix();
    for (const std::string& part : airframe_parts) snap.objects.push_back({airframe, part, T, {0.7f, 0.7f, 0.7f}});
    Eigen::Isometry3d B = Eigen::Isometry3d::Identity();
    B.translation() = Eigen::Vector3d(1.5, 0.0, 2.0);
    snap.objects.push_back({branch, "", B, {0.45f, 0.33f, 0.2f}});
    snap.objects.push_back({tree, "", Eigen::Isometry3d::Identity(), {0.4f, 0.28f, 0.18f}, 1.0f, true});
    snap.focus_W_m = T.translation();
    snap.cut_point_W_m = Eigen::Vector3d(1.5, 0.0, 2.5);
    cv::Mat frame = renderer.render(snap, render::cameraFor("chase", snap));
    draw_s += renderer.lastTimings().draw_s;
    read_s += renderer.lastTimings().readback_s;
    auto a = Clock::now();
    render::Overlay ov;
    ov.t_s = t;
    ov.phase = "cut";
    ov.controller = "nftsm";
    ov.saw_state = "cutting";
    ov.allocation_mode = "contact";
    ov.cut_depth_m = 0.02;
    ov.cut_diameter_m = 0.04;
    for (int k = 0; k < 200; ++k) ov.eso_history.emplace_back(std::sin(0.05 * k), std::sin(0.05 * k + 0.1));
    ov.checks_status = "cut: in progress";
    render::annotate(frame, ov);
    annotate_s += since(a);
    writer.write(frame);  // queued: the encoder thread compresses it while the next frame renders
  }
  auto a = Clock::now();
  writer.close();
  const double drain_s = since(a);
  const double total_s = since(start);
  std::filesystem::remove_all(dir);
  const double per = 1000.0 / frames;
  std::printf("bench_render: %dx%d, %d frames on %s\n", width, height, frames, renderer.description().c_str());
  std::printf("  render %.1f ms  readback %.1f ms  annotate %.1f ms  per frame on the main thread\n", draw_s * per,
              read_s * per, annotate_s * per);
  std::printf("  encode %.1f ms per frame on the encoder thread; the main thread waited %.1f ms per frame for it,\n"
              "  and %.0f ms at the end for the last frames\n",
              writer.encodeSeconds() * per, writer.waitSeconds() * per, drain_s * 1000.0);
  std::printf("  %.1f frames per second (target at 1280x720 on this machine: 30)\n", frames / total_s);
  return 0;
}
