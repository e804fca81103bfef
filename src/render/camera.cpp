#include "render/camera.h"

#include <cmath>
#include <numbers>
#include <limits>
#include <stdexcept>

namespace skyprune::render {

Eigen::Matrix4d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d s = f.cross(up);
  if (s.norm() < 1e-9 * std::max(1.0, up.norm())) {
    // Looking straight along `up`: any perpendicular works, take the one from the world x axis.
    s = f.cross(std::abs(f.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY());
  }
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.block<1, 3>(0, 0) = s.transpose();
  M.block<1, 3>(1, 0) = u.transpose();
  M.block<1, 3>(2, 0) = -f.transpose();
  M(0, 3) = -s.dot(eye);
  M(1, 3) = -u.dot(eye);
  M(2, 3) = f.dot(eye);
  return M;
}

Eigen::Matrix4d perspective(double fov_y_rad, double aspect, double near_m, double far_m) {
  const double f = 1.0 / std::tan(0.5 * fov_y_rad);
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = f / aspect;
  P(1, 1) = f;
  P(2, 2) = (far_m + near_m) / (near_m - far_m);
  P(2, 3) = 2.0 * far_m * near_m / (near_m - far_m);
  P(3, 2) = -1.0;
  return P;
}

Eigen::Matrix4d orthographic(double left, double right, double bottom, double top, double near_m, double far_m) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  P(0, 0) = 2.0 / (right - left);
  P(1, 1) = 2.0 / (top - bottom);
  P(2, 2) = -2.0 / (far_m - near_m);
  P(0, 3) = -(right + left) / (right - left);
  P(1, 3) = -(top + bottom) / (top - bottom);
  P(2, 3) = -(far_m + near_m) / (far_m - near_m);
  return P;
}

Eigen::Vector2d projectToPixel(const Eigen::Matrix4d& view, const Eigen::Matrix4d& proj, const Eigen::Vector3d& p_W,
                               int width, int height) {
  const Eigen::Vector4d clip = proj * view * p_W.homogeneous();
  if (clip.w() <= 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  const double x_ndc = clip.x() / clip.w();
  const double y_ndc = clip.y() / clip.w();
  // NDC y points up; the returned frame has its top row first, so pixel y points down.
  return {0.5 * (x_ndc + 1.0) * width, 0.5 * (1.0 - y_ndc) * height};
}

const std::vector<std::string>& cameraNames() {
  static const std::vector<std::string> names{"cut", "chase", "side", "saw"};
  return names;
}

CameraPose cameraFor(const std::string& name, const Snapshot& snapshot) {
  const double cy = std::cos(snapshot.robot_yaw_rad), sy = std::sin(snapshot.robot_yaw_rad);
  const Eigen::Vector3d forward_W(cy, sy, 0.0);
  const Eigen::Vector3d left_W(-sy, cy, 0.0);
  CameraPose pose;
  if (name == "cut") {
    // Three-quarter view from the saw's (the robot's right) side and a little ahead, above the
    // blade's plane: the blade's face, the cut on the branch's near side and the whole airframe. It
    // aims between the robot and the cut point, nearer the robot, so the airframe sits left of the
    // centre, the saw and the cut right of it and the trunk (0.8 m beyond the cut) at the frame's
    // edge; it follows the contact as the robot closes in, and leaves room below the cut for the
    // falling piece.
    const Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();
    pose.target = 0.4 * snapshot.cut_point_W_m + 0.6 * snapshot.focus_W_m - 0.10 * up_W;
    pose.eye = pose.target + 0.35 * forward_W - 1.55 * left_W + 0.45 * up_W;
    pose.fov_y_rad = 46.0 * std::numbers::pi / 180.0;
  } else if (name == "chase") {
    // 2.6 m behind, 1.1 m above: the whole airframe (1.4 m across) and the branch ahead fit in 50 deg.
    pose.target = snapshot.focus_W_m;
    pose.eye = snapshot.focus_W_m - 2.6 * forward_W + Eigen::Vector3d(0, 0, 1.1);
    pose.fov_y_rad = 50.0 * std::numbers::pi / 180.0;
  } else if (name == "side") {
    // From -y of W looking along +y, framing the midpoint of robot and cut so both stay in view.
    pose.target = 0.5 * (snapshot.focus_W_m + snapshot.cut_point_W_m);
    pose.eye = pose.target + Eigen::Vector3d(0, -3.2, 0.35);
    pose.fov_y_rad = 45.0 * std::numbers::pi / 180.0;
  } else if (name == "saw") {
    // Just over half a metre off the cut, from the robot's right and a little below the blade: under
    // the rotor plane, so the front-right rotor does not fill the view.
    pose.target = snapshot.cut_point_W_m;
    pose.eye = snapshot.cut_point_W_m - 0.1 * forward_W - 0.55 * left_W + Eigen::Vector3d(0, 0, -0.08);
    pose.fov_y_rad = 40.0 * std::numbers::pi / 180.0;
  } else {
    std::string list;
    for (const std::string& n : cameraNames()) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown camera '" + name + "' (expected one of: " + list + ")");
  }
  return pose;
}

}  // namespace skyprune::render
