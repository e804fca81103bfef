// The video's cameras on a pruning job (job_three_branches): the robot stays in the default view in
// every frame, transit and return included; each branch's cut point is in view while it is cut; the
// composite's saw tile looks at the robot's saw wherever the robot is; the power line and its
// clearance are in the scene.
#include "render/camera.h"
#include "render/snapshot.h"
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <vector>

using namespace skyprune;
using namespace skyprune::sim;

namespace {

constexpr int kW = 1280, kH = 720;

Eigen::Vector2d project(const render::CameraPose& cam, const Eigen::Vector3d& p_W) {
  const Eigen::Matrix4d view = render::lookAt(cam.eye, cam.target, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix4d proj = render::perspective(cam.fov_y_rad, double(kW) / kH, 0.03, 500.0);  // as the renderer
  return render::projectToPixel(view, proj, p_W, kW, kH);
}

/// Inside the frame with `margin` of its width to spare on every side.
bool inside(const Eigen::Vector2d& p, double margin) {
  const double m = margin * kW;
  return std::isfinite(p.x()) && p.x() > m && p.x() < kW - m && p.y() > m && p.y() < kH - m;
}

}  // namespace

class JobFramingTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::filesystem::path root = SKYPRUNE_SOURCE_DIR;
    scenario_ = std::make_unique<Scenario>(loadScenario(root / "scenarios/job_three_branches.yaml"));
    RunOptions o;
    // One folder per process: ctest runs each test in its own process, several at once.
    o.out_dir = std::filesystem::temp_directory_path() / ("skyprune_test_job_framing_" + std::to_string(::getpid()));
    VideoOptions v;
    v.mp4 = false;  // the snapshots are what the test needs; the sink renders them tiny
    v.width = 64;
    v.height = 36;
    v.quality = "preview";
    o.video = v;
    o.on_frame = [](const render::Snapshot& snap) { frames_.push_back(snap); };
    result_ = std::make_unique<RunResult>(runScenario(*scenario_, o));
    std::filesystem::remove_all(o.out_dir);
  }
  static void TearDownTestSuite() {
    frames_.clear();
    scenario_.reset();
    result_.reset();
  }
  static std::unique_ptr<Scenario> scenario_;
  static std::unique_ptr<RunResult> result_;
  static std::vector<render::Snapshot> frames_;
};
std::unique_ptr<Scenario> JobFramingTest::scenario_;
std::unique_ptr<RunResult> JobFramingTest::result_;
std::vector<render::Snapshot> JobFramingTest::frames_;

TEST_F(JobFramingTest, TheDefaultCameraKeepsTheRobotInViewInEveryFrame) {
  ASSERT_GT(frames_.size(), 30u * 60u) << "the job runs for over a minute";
  int far = 0;  // frames away from the work (transit, return): the camera follows the robot
  for (const render::Snapshot& snap : frames_) {
    const render::CameraPose cam = render::cameraFor("cut", snap);
    // The airframe's centre with a tenth of the frame to spare, and the saw.
    EXPECT_TRUE(inside(project(cam, snap.focus_W_m), 0.10)) << "t = " << snap.t_s << " s: the robot at "
                                                            << project(cam, snap.focus_W_m).transpose();
    EXPECT_TRUE(inside(project(cam, snap.tool_W_m), 0.03)) << "t = " << snap.t_s << " s: the saw at "
                                                           << project(cam, snap.tool_W_m).transpose();
    if (render::workBlend(snap) > 0.0) ++far;
  }
  // The test means something only if the robot was away from its work for a while (the camera
  // then follows it).
  EXPECT_GT(far, 30 * 10) << "frames in transit";
}

TEST_F(JobFramingTest, EachCutIsInViewWhileItIsCut) {
  ASSERT_TRUE(result_->job.has_value());
  int checked = 0;
  for (const auto& target : result_->job->targets) {
    if (!target.cut || !target.cut->first_contact_s || !target.cut->separation_s) continue;
    for (const render::Snapshot& snap : frames_) {
      if (snap.t_s < *target.cut->first_contact_s || snap.t_s > *target.cut->separation_s) continue;
      const render::CameraPose cam = render::cameraFor("cut", snap);
      EXPECT_TRUE(inside(project(cam, snap.cut_point_W_m), 0.05))
          << "branch " << target.branch << " at t = " << snap.t_s << " s: its cut at "
          << project(cam, snap.cut_point_W_m).transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 30) << "frames during the cuts";
}

TEST_F(JobFramingTest, TheSawTileLooksAtTheRobotsSawWhereverTheRobotIs) {
  for (const render::Snapshot& snap : frames_) {
    const render::CameraPose cam = render::cameraFor("saw", snap);
    EXPECT_TRUE(inside(project(cam, snap.tool_W_m), 0.05)) << "t = " << snap.t_s << " s: the saw at "
                                                           << project(cam, snap.tool_W_m).transpose();
    // and not up at the sky: it looks down or level within 30 degrees.
    EXPECT_LT((cam.target - cam.eye).normalized().z(), 0.5) << "t = " << snap.t_s;
  }
}

TEST_F(JobFramingTest, ThePowerLineAndItsClearanceAreDrawn) {
  ASSERT_FALSE(frames_.empty());
  const render::Snapshot& snap = frames_.front();
  const std::string tube = render::kerfMeshPath(1.0);
  int conductors = 0, clearances = 0;
  for (const render::MeshInstance& obj : snap.objects) {
    if (obj.mesh_path != tube) continue;
    // The tube's radius is its scale across its axis.
    const double radius_m = obj.pose_W.linear().col(0).norm();
    if (obj.alpha < 1.0f && std::abs(radius_m - scenario_->power_line.clearance_m) < 1e-9) ++clearances;
    if (obj.alpha == 1.0f && radius_m < 0.05) ++conductors;
  }
  const int spans = static_cast<int>(scenario_->power_line.points_m.size()) - 1;
  EXPECT_EQ(conductors, spans);
  EXPECT_EQ(clearances, spans);
}
