// Camera math (pure, OpenGL conventions) and the named cameras a run can ask for.
#pragma once

#include "render/snapshot.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace skyprune::render {

/// View matrix W -> eye (right-handed, the camera looks down its -z), as gluLookAt builds it.
/// Precondition: eye != target. If `up` is parallel to the view direction another up is chosen.
Eigen::Matrix4d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up);

/// Projection eye -> clip as gluPerspective: fov_y_rad in (0, pi), aspect = width / height,
/// 0 < near_m < far_m. Depth maps to NDC [-1, 1].
Eigen::Matrix4d perspective(double fov_y_rad, double aspect, double near_m, double far_m);

/// Orthographic projection eye -> clip as glOrtho (the sun's shadow map uses it).
Eigen::Matrix4d orthographic(double left, double right, double bottom, double top, double near_m, double far_m);

/// Pixel coordinates of the world point p_W: (0, 0) is the top-left corner of the top-left pixel, x to
/// the right, y down (the frame as Renderer::render returns it); the image centre is (w/2, h/2).
/// A point behind the camera gives NaN in both coordinates.
Eigen::Vector2d projectToPixel(const Eigen::Matrix4d& view, const Eigen::Matrix4d& proj, const Eigen::Vector3d& p_W,
                               int width, int height);

struct CameraPose {
  Eigen::Vector3d eye = Eigen::Vector3d(-3, 0, 1.5);  ///< W, m
  Eigen::Vector3d target = Eigen::Vector3d::Zero();   ///< W, m
  double fov_y_rad = 0.87;                             ///< vertical field of view
};

/// Names cameraFor accepts, in the order a help text would list them.
const std::vector<std::string>& cameraNames();

/// cut:   the default: near the work, a three-quarter view from the saw's side, a little ahead and
///        just above the blade's plane, aimed between the cut point and the robot: blade, cut point
///        and airframe in view and in the clear through approach, cut, separation and the falling
///        piece; away from it (workBlend) it follows the robot from the same side, farther back;
/// chase: behind and above the robot along its yaw, looking at its CoM;
/// side:  from the robot's side, looking along +y of W between the robot and the work;
/// saw:   close-up of the blade region around the cut point (the robot's own saw away from the work).
/// Throws std::invalid_argument for another name (the message lists the names).
CameraPose cameraFor(const std::string& name, const Snapshot& snapshot);

/// How far the robot is from its work, for the cameras: 0 with its tool within 1.2 m of the cut
/// point, 1 from 2.5 m, smooth (smoothstep) between.
double workBlend(const Snapshot& snapshot);

/// The default camera's inset near the work: the saw close up, 0.33 m off the cut and a little
/// above the blade's plane, so that the kerf reads.
CameraPose sawInsetCamera(const Snapshot& snapshot);

/// The view that follows a falling piece (the default camera's inset after a separation): from the
/// default camera's side, 1.3 m back from the piece and 1.4 m above it, aimed at it.
CameraPose pieceCamera(const Snapshot& snapshot, const Eigen::Vector3d& piece_W_m);

}  // namespace skyprune::render
