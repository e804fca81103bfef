#include "render/camera.h"

#include <algorithm>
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

double workBlend(const Snapshot& snapshot) {
  // Near the work (the tool within 1.2 m of the cut point: the advance, the cut and the back-off)
  // 0; from 2.5 m (a job's transit and return) 1; smooth between, so the view never jumps.
  const double d = (snapshot.cut_point_W_m - snapshot.tool_W_m).norm();
  const double u = std::clamp((d - 1.2) / (2.5 - 1.2), 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

namespace {

// What the close views look at: the cut point while the tool is at it (within 0.2 m: the stand-off,
// the advance, the cut), the robot's own tool point from 0.45 m (a close view half a metre off would
// lose a saw more than that away from what it aims at), smooth between.
Eigen::Vector3d workPoint(const Snapshot& snapshot) {
  const double d = (snapshot.cut_point_W_m - snapshot.tool_W_m).norm();
  const double u = std::clamp((d - 0.2) / (0.45 - 0.2), 0.0, 1.0);
  const double a = u * u * (3.0 - 2.0 * u);
  return (1.0 - a) * snapshot.cut_point_W_m + a * snapshot.tool_W_m;
}

}  // namespace

CameraPose pieceCamera(const Snapshot& snapshot, const Eigen::Vector3d& piece_W_m) {
  // From the default camera's side of the work, 1.3 m back and 1.4 m up, looking down on the piece:
  // the piece as it falls and the ground it lands on, over the stump and the limb rather than
  // behind them.
  const CameraPose cut = cameraFor("cut", snapshot);
  Eigen::Vector3d back = cut.eye - cut.target;
  back.z() = 0.0;
  if (back.norm() < 1e-6) back = Eigen::Vector3d(-1, 0, 0);
  CameraPose pose;
  pose.target = piece_W_m;
  pose.eye = piece_W_m + 1.3 * back.normalized() + Eigen::Vector3d(0, 0, 1.4);
  pose.fov_y_rad = 50.0 * std::numbers::pi / 180.0;
  return pose;
}

CameraPose sawInsetCamera(const Snapshot& snapshot) {
  // 0.33 m off the cut, from the robot's right and a little ahead, 0.14 m above the blade's plane,
  // looking down onto the blade's face: the kerf's notch on the bark beside the blade reads.
  const double cy = std::cos(snapshot.robot_yaw_rad), sy = std::sin(snapshot.robot_yaw_rad);
  const Eigen::Vector3d forward_W(cy, sy, 0.0), left_W(-sy, cy, 0.0);
  CameraPose pose;
  pose.target = workPoint(snapshot);
  pose.eye = pose.target + 0.06 * forward_W - 0.30 * left_W + Eigen::Vector3d(0, 0, 0.14);
  pose.fov_y_rad = 36.0 * std::numbers::pi / 180.0;
  return pose;
}

CameraPose cameraFor(const std::string& name, const Snapshot& snapshot) {
  const double cy = std::cos(snapshot.robot_yaw_rad), sy = std::sin(snapshot.robot_yaw_rad);
  const Eigen::Vector3d forward_W(cy, sy, 0.0);
  const Eigen::Vector3d left_W(-sy, cy, 0.0);
  CameraPose pose;
  if (name == "cut") {
    // Near the work: a three-quarter view from the saw's (the robot's right) side and a little
    // ahead, above the blade's plane: the blade's face, the cut on the branch's near side and the
    // whole airframe. It aims between the robot and the cut point, nearer the robot, so the airframe
    // sits left of the centre, the saw and the cut right of it and the trunk (0.8 m beyond the cut)
    // at the frame's edge; it follows the contact as the robot closes in, and leaves room below the
    // cut for the falling piece.
    // Away from it (a job's transit and return) it follows the robot from the same side, farther
    // back, aimed half a metre over the robot: the airframe below the centre, and above it what it
    // flies past and under (a job's power line).
    const Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d work_target = 0.4 * snapshot.cut_point_W_m + 0.6 * snapshot.focus_W_m - 0.10 * up_W;
    const Eigen::Vector3d work_eye = work_target + 0.35 * forward_W - 1.55 * left_W + 0.45 * up_W;
    const Eigen::Vector3d follow_target = snapshot.focus_W_m + 0.5 * up_W;
    const Eigen::Vector3d follow_eye = snapshot.focus_W_m + 1.0 * forward_W - 3.4 * left_W + 1.0 * up_W;
    const double a = workBlend(snapshot);
    pose.target = (1.0 - a) * work_target + a * follow_target;
    pose.eye = (1.0 - a) * work_eye + a * follow_eye;
    pose.fov_y_rad = (46.0 + 9.0 * a) * std::numbers::pi / 180.0;
  } else if (name == "chase") {
    // 2.6 m behind, 1.1 m above: the whole airframe (1.4 m across) and the branch ahead fit in 50 deg.
    pose.target = snapshot.focus_W_m;
    pose.eye = snapshot.focus_W_m - 2.6 * forward_W + Eigen::Vector3d(0, 0, 1.1);
    pose.fov_y_rad = 50.0 * std::numbers::pi / 180.0;
  } else if (name == "side") {
    // From -y of W looking along +y, framing the midpoint of robot and work so both stay in view.
    pose.target = 0.5 * (snapshot.focus_W_m + workPoint(snapshot));
    pose.eye = pose.target + Eigen::Vector3d(0, -3.2, 0.35);
    pose.fov_y_rad = 45.0 * std::numbers::pi / 180.0;
  } else if (name == "saw") {
    // Just over half a metre off the cut, from the robot's right and a little below the blade: under
    // the rotor plane, so the front-right rotor does not fill the view. Away from the work it looks
    // at the robot's own saw (not at a cut point metres away, which left only sky in view).
    pose.target = workPoint(snapshot);
    pose.eye = pose.target - 0.1 * forward_W - 0.55 * left_W + Eigen::Vector3d(0, 0, -0.08);
    pose.fov_y_rad = 40.0 * std::numbers::pi / 180.0;
  } else {
    std::string list;
    for (const std::string& n : cameraNames()) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown camera '" + name + "' (expected one of: " + list + ")");
  }
  return pose;
}

}  // namespace skyprune::render
