#include "render/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

using namespace skyprune::render;

namespace {
constexpr double kPxTol = 1e-6;
}

TEST(Camera, TargetProjectsToImageCentre) {
  const Eigen::Vector3d eye(-3, 1, 2), target(0.5, -0.2, 1.1);
  const Eigen::Matrix4d V = lookAt(eye, target, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix4d P = perspective(0.9, 640.0 / 360.0, 0.05, 100);
  const Eigen::Vector2d px = projectToPixel(V, P, target, 640, 360);
  EXPECT_NEAR(px.x(), 320.0, kPxTol);
  EXPECT_NEAR(px.y(), 180.0, kPxTol);
}

TEST(Camera, OffsetAlongRightAndUpLandsWhereTheFovSays) {
  const Eigen::Vector3d eye(-3, 0, 1), target(0, 0, 1);
  const double fov = 60.0 * std::numbers::pi / 180.0, aspect = 640.0 / 480.0, d = 0.5, D = 3.0;
  const Eigen::Matrix4d V = lookAt(eye, target, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix4d P = perspective(fov, aspect, 0.1, 50);
  // Looking along +x with z up, the camera's right is -y of W.
  const Eigen::Vector2d right = projectToPixel(V, P, target + Eigen::Vector3d(0, -d, 0), 640, 480);
  const double f = 1.0 / std::tan(fov / 2);
  EXPECT_NEAR(right.x(), 320.0 + (d / D) * f / aspect * 320.0, kPxTol);
  EXPECT_NEAR(right.y(), 240.0, kPxTol);
  const Eigen::Vector2d up = projectToPixel(V, P, target + Eigen::Vector3d(0, 0, d), 640, 480);
  EXPECT_NEAR(up.x(), 320.0, kPxTol);
  EXPECT_NEAR(up.y(), 240.0 - (d / D) * f * 240.0, kPxTol);  // above -> smaller row (top-first)
}

TEST(Camera, PerspectiveMapsNearAndFarToNdcLimits) {
  const Eigen::Matrix4d P = perspective(1.0, 1.5, 0.2, 80);
  for (const auto& [z, ndc] : {std::pair{-0.2, -1.0}, std::pair{-80.0, 1.0}}) {
    const Eigen::Vector4d c = P * Eigen::Vector4d(0, 0, z, 1);
    EXPECT_NEAR(c.z() / c.w(), ndc, 1e-12) << "eye z " << z;
  }
}

TEST(Camera, PointBehindCameraIsNan) {
  const Eigen::Matrix4d V = lookAt({0, 0, 0}, {1, 0, 0}, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix4d P = perspective(1.0, 1.0, 0.1, 10);
  EXPECT_TRUE(std::isnan(projectToPixel(V, P, {-1, 0, 0}, 10, 10).x()));
}

TEST(Camera, LookAtStraightDownStaysFinite) {
  const Eigen::Matrix4d V = lookAt({0, 0, 5}, {0, 0, 0}, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(V.allFinite());
  const Eigen::Matrix3d R = V.block<3, 3>(0, 0);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
}

TEST(Camera, NamedCamerasFrameTheirTargets) {
  Snapshot s;
  s.focus_W_m = {2, 1, 1.5};
  s.robot_yaw_rad = std::numbers::pi / 2;  // heading +y
  s.cut_point_W_m = {2, 1.7, 1.4};
  s.tool_W_m = {2, 1.65, 1.4};  // the saw at the cut
  const CameraPose chase = cameraFor("chase", s);
  EXPECT_LT(chase.eye.y(), s.focus_W_m.y() - 1.0);  // behind along the yaw
  EXPECT_NEAR(chase.eye.x(), s.focus_W_m.x(), 1e-9);
  EXPECT_GT(chase.eye.z(), s.focus_W_m.z());
  const CameraPose side = cameraFor("side", s);
  const Eigen::Vector3d dir = (side.target - side.eye).normalized();
  EXPECT_GT(dir.y(), 0.99);  // looking along +y of W
  const CameraPose saw = cameraFor("saw", s);
  EXPECT_EQ(saw.target, s.cut_point_W_m);
  EXPECT_LT((saw.eye - s.cut_point_W_m).norm(), 1.0);
  // The robot 3 m from the cut (a job's transit): the saw view looks at its own saw.
  s.tool_W_m = {2, -1.3, 1.4};
  const CameraPose saw_away = cameraFor("saw", s);
  EXPECT_EQ(saw_away.target, s.tool_W_m);
  EXPECT_LT((saw_away.eye - s.tool_W_m).norm(), 1.0);
}

TEST(Camera, UnknownNameListsTheNames) {
  try {
    cameraFor("drone", Snapshot{});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const char* n : {"drone", "chase", "side", "saw"}) EXPECT_NE(msg.find(n), std::string::npos) << msg;
  }
}
