#include "render/renderer.h"

#include "assets/mesh.h"
#include "assets/procedural_mesh.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <utility>
#include <vector>

using namespace skyprune::render;

namespace {

const std::string kAirframe = std::string(SKYPRUNE_SOURCE_DIR) + "/assets/meshes/airframe.obj";
constexpr int kW = 160, kH = 90;

Snapshot airframeScene() {
  Snapshot s;
  s.focus_W_m = {0.5, -0.3, 1.2};
  s.robot_yaw_rad = 0.4;
  s.cut_point_W_m = s.focus_W_m + Eigen::Vector3d(0.6, 0.25, -0.1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(s.focus_W_m);
  T.rotate(Eigen::AngleAxisd(s.robot_yaw_rad, Eigen::Vector3d::UnitZ()));
  s.objects.push_back({kAirframe, "", T, {0.9f, 0.5f, 0.1f}});
  return s;
}

// One small renderer for the suite: context creation and shader compilation are the slow part.
class RendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { renderer_ = std::make_unique<Renderer>(kW, kH, 4, 512); }
  static void TearDownTestSuite() { renderer_.reset(); }
  static std::unique_ptr<Renderer> renderer_;
};
std::unique_ptr<Renderer> RendererTest::renderer_;

}  // namespace

TEST_F(RendererTest, FrameHasTheRequestedShapeAndType) {
  const Snapshot s = airframeScene();
  const cv::Mat f = renderer_->render(s, cameraFor("chase", s));
  EXPECT_EQ(f.cols, kW);
  EXPECT_EQ(f.rows, kH);
  EXPECT_EQ(f.type(), CV_8UC3);
  EXPECT_FALSE(renderer_->description().empty());
}

TEST_F(RendererTest, SameSnapshotRendersIdenticalPixels) {
  const Snapshot s = airframeScene();
  const CameraPose cam = cameraFor("chase", s);
  const cv::Mat a = renderer_->render(s, cam);
  const cv::Mat b = renderer_->render(s, cam);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST_F(RendererTest, AirframeChangesPixelsAtItsProjection) {
  const Snapshot s = airframeScene();
  const CameraPose cam = cameraFor("chase", s);
  Snapshot empty = s;
  empty.objects.clear();
  const cv::Mat with = renderer_->render(s, cam);
  const cv::Mat without = renderer_->render(empty, cam);
  const Eigen::Matrix4d V = lookAt(cam.eye, cam.target, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix4d P = perspective(cam.fov_y_rad, double(kW) / kH, 0.03, 500.0);
  const Eigen::Vector2d px = projectToPixel(V, P, s.focus_W_m, kW, kH);
  ASSERT_GT(px.x(), 10);
  ASSERT_LT(px.x(), kW - 10);
  const cv::Rect near(int(px.x()) - 6, int(px.y()) - 6, 12, 12);
  cv::Mat diff;
  cv::absdiff(with(near), without(near), diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1) > 20), near.area() / 2) << "around pixel " << px.transpose();
  // A corner far from the robot (top left: sky) is the same in both.
  const cv::Rect corner(0, 0, 12, 8);
  EXPECT_EQ(cv::norm(with(corner), without(corner), cv::NORM_INF), 0.0);
}

TEST_F(RendererTest, SinglePartIsDrawnAndUnknownPartNamed) {
  Snapshot s = airframeScene();
  s.objects[0].part = "hull";
  EXPECT_NO_THROW(renderer_->render(s, cameraFor("side", s)));
  s.objects[0].part = "propeller9";
  try {
    renderer_->render(s, cameraFor("side", s));
    FAIL() << "expected RenderError";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("propeller9"), std::string::npos) << e.what();
  }
}

TEST_F(RendererTest, MissingMeshNamesThePath) {
  Snapshot s = airframeScene();
  s.objects[0].mesh_path = "/nonexistent/dir/no_such_mesh.obj";
  try {
    renderer_->render(s, cameraFor("chase", s));
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/no_such_mesh.obj"), std::string::npos) << e.what();
  }
}

TEST(EglContext, BadDeviceIndexFromEnvironmentIsAClearError) {
  const char* old = std::getenv("SKYPRUNE_EGL_DEVICE");
  const std::string saved = old ? old : "";
  setenv("SKYPRUNE_EGL_DEVICE", "999", 1);
  try {
    EglContext ctx;
    FAIL() << "expected RenderError";
  } catch (const RenderError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("SKYPRUNE_EGL_DEVICE=999"), std::string::npos) << msg;
  }
  if (old) {
    setenv("SKYPRUNE_EGL_DEVICE", saved.c_str(), 1);
  } else {
    unsetenv("SKYPRUNE_EGL_DEVICE");
  }
}

TEST_F(RendererTest, TranslucentMeshBlendsOverWhatIsBehindIt) {
  // A disc drawn at alpha 0.3 over the ground: each pixel it covers lies between the ground alone
  // and the disc drawn opaque, at ~0.3 of the way (8-bit rounding and the sky's and ground's own
  // gradients aside: within 4 levels per channel). Both kinds: a closed disc (the airframe's rotor
  // part, through the depth pass, so it blends once and not once per face) and a flat one (the
  // propeller's blur disc, blended straight).
  const std::string propeller = std::string(SKYPRUNE_SOURCE_DIR) + "/assets/meshes/propeller.obj";
  Renderer r(kW, kH, 4, 0);  // no sun map: the opaque disc's shadow on the ground would count as cover
  for (const auto& [mesh, part] : {std::pair<std::string, std::string>{kAirframe, "rotor1"}, {propeller, "blur_disc"}}) {
    Snapshot s = airframeScene();
    s.objects[0].mesh_path = mesh;
    s.objects[0].part = part;
    s.objects[0].rgb = {0.9f, 0.1f, 0.1f};
    const CameraPose cam = cameraFor("chase", s);
    Snapshot empty = s;
    empty.objects.clear();
    Snapshot translucent = s;
    translucent.objects[0].alpha = 0.3f;
    const cv::Mat bg = r.render(empty, cam), solid = r.render(s, cam);
    const cv::Mat blended = r.render(translucent, cam);
    int covered = 0, off = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const cv::Vec3b b = bg.at<cv::Vec3b>(y, x), o = solid.at<cv::Vec3b>(y, x), m = blended.at<cv::Vec3b>(y, x);
        if (cv::norm(cv::Vec3d(o) - cv::Vec3d(b)) < 60) continue;  // not (fully) covered by the disc
        ++covered;
        for (int c = 0; c < 3; ++c) off += std::abs(m[c] - (b[c] + 0.3 * (o[c] - b[c]))) > 4.0 ? 1 : 0;
      }
    }
    EXPECT_GT(covered, 20) << part;
    EXPECT_EQ(off, 0) << part << ": channels off the blend by more than 4 levels";
  }
}

TEST_F(RendererTest, PropellerAngleMovesItsPixelsAndAlphaOutOfRangeIsAnError) {
  const std::string propeller = std::string(SKYPRUNE_SOURCE_DIR) + "/assets/meshes/propeller.obj";
  Snapshot s;
  s.focus_W_m = {0.0, 0.0, 1.0};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(s.focus_W_m);
  s.objects.push_back({propeller, "", T, {0.1f, 0.1f, 0.1f}});
  CameraPose top;  // straight down onto the hub from 1.5 m
  top.eye = s.focus_W_m + Eigen::Vector3d(0.0, 0.001, 1.5);
  top.target = s.focus_W_m;
  top.fov_y_rad = 0.6;
  Snapshot turned = s;
  turned.objects[0].pose_W.rotate(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const cv::Mat a = renderer_->render(s, top), b = renderer_->render(turned, top);
  const cv::Mat a2 = renderer_->render(s, top);
  EXPECT_EQ(cv::norm(a, a2, cv::NORM_INF), 0.0);
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1) > 40), 40) << "a quarter turn must move the blades";
  s.objects[0].alpha = 0.0f;
  EXPECT_THROW(renderer_->render(s, top), RenderError);
}

namespace {

// A 0.3 m radius post, 3 m tall, at the origin: scenery for the layer tests.
std::string postMesh() {
  const std::string path = (std::filesystem::temp_directory_path() / "skyprune_test_post.obj").string();
  skyprune::assets::writeObj(path, {skyprune::assets::frustumMesh("post", {0, 0, 0}, {0, 0, 3}, 0.3, 0.3, 24)}, "test");
  return path;
}

CameraPose lookingAlongX(double height_m) {
  CameraPose c;
  c.eye = {-3.0, 0.0, height_m};
  c.target = {3.0, 0.0, height_m};
  c.fov_y_rad = 0.5;
  return c;
}

}  // namespace

TEST_F(RendererTest, MeshBehindSceneryStaysHidden) {
  // The robot's layer is multisampled apart from the scenery: behind the post it must not show.
  Snapshot s;
  s.focus_W_m = {1.5, 0.0, 1.5};
  s.objects.push_back({postMesh(), "", Eigen::Isometry3d::Identity(), {0.4f, 0.3f, 0.2f}, 1.0f, true});
  Snapshot with = s;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(1.5, 0.0, 1.5);
  with.objects.push_back({kAirframe, "hull", T, {0.9f, 0.1f, 0.1f}});
  const CameraPose cam = lookingAlongX(1.5);
  const cv::Mat a = renderer_->render(s, cam), b = renderer_->render(with, cam);
  // The post covers the middle columns of the frame; the hull (0.42 m long, 0.3 m wide) hides behind it.
  const cv::Rect middle(kW / 2 - 4, kH / 2 - 4, 8, 8);
  EXPECT_EQ(cv::norm(a(middle), b(middle), cv::NORM_INF), 0.0);
  // Seen from the side instead, the hull is there.
  CameraPose side;
  side.eye = {1.5, -3.0, 1.5};
  side.target = {1.5, 0.0, 1.5};
  side.fov_y_rad = 0.5;
  EXPECT_GT(cv::norm(renderer_->render(s, side)(middle), renderer_->render(with, side)(middle), cv::NORM_INF), 50.0);
}

TEST(RendererLayers, MultisamplingChangesOnlyTheEdges) {
  // Shading runs once per pixel either way, so with and without multisampling the frames agree
  // except where an edge crosses a pixel: every pixel that differs (by more than 2 levels) has a
  // neighbour of another colour in the single-sampled frame (a step of more than 8 levels), and
  // there are such pixels (the edges are antialiased).
  Snapshot s = airframeScene();
  const CameraPose cam = cameraFor("chase", s);
  Renderer ms(kW, kH, 4, 0), ss(kW, kH, 0, 0);
  const cv::Mat a = ms.render(s, cam), b = ss.render(s, cam);
  cv::Mat hi, lo, step, diff;
  cv::dilate(b, hi, cv::Mat());
  cv::erode(b, lo, cv::Mat());
  cv::subtract(hi, lo, step);
  std::vector<cv::Mat> ch;
  cv::split(step, ch);
  const cv::Mat edge = cv::max(cv::max(ch[0], ch[1]), ch[2]) > 8;
  cv::absdiff(a, b, diff);
  cv::split(diff, ch);
  const cv::Mat differs = cv::max(cv::max(ch[0], ch[1]), ch[2]) > 2;
  EXPECT_GT(cv::countNonZero(differs), 10) << "multisampling must change the edge pixels";
  EXPECT_EQ(cv::countNonZero(differs & ~edge), 0) << "and nothing else";
}

TEST(RendererLayers, ShadowedPatchOfGroundJoinsTheRestWithoutASeam) {
  // With the sun's map, shadows fall on a patch of ground drawn apart from the backdrop. Against
  // the same frame without shadows, every pixel that changes by more than 2 levels is darker (a
  // shadow), and fewer than 1 % change by 1 or 2 levels (rounding where the two meet).
  Snapshot s = airframeScene();
  const CameraPose cam = cameraFor("side", s);
  Renderer lit(kW, kH, 0, 1024), flat(kW, kH, 0, 0);
  cv::Mat a, b;
  cv::cvtColor(lit.render(s, cam), a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(flat.render(s, cam), b, cv::COLOR_BGR2GRAY);
  cv::Mat darker, lighter;
  cv::subtract(b, a, darker);
  cv::subtract(a, b, lighter);
  Snapshot empty = s;
  empty.objects.clear();
  cv::Mat mesh_mask;
  cv::cvtColor(flat.render(empty, cam), mesh_mask, cv::COLOR_BGR2GRAY);
  cv::absdiff(mesh_mask, b, mesh_mask);
  const cv::Mat ground = mesh_mask == 0;  // pixels the airframe does not cover
  EXPECT_GT(cv::countNonZero((darker > 20) & ground), 5) << "a shadow on the ground";
  EXPECT_EQ(cv::countNonZero((lighter > 2) & ground), 0);
  const int small = cv::countNonZero(((darker > 0) & (darker <= 2)) & ground) + cv::countNonZero(((lighter > 0) & (lighter <= 2)) & ground);
  EXPECT_LT(small, kW * kH / 100);
}
