// What the renderer sees of one frame: plain data copied out of the simulation (no Bullet here).
// Frames follow common/frames.h: W is the world frame, z up, metres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace skyprune::render {

/// One mesh (or one named part of a mesh file) placed in the world.
struct MeshInstance {
  std::string mesh_path;  ///< any file assets::loadMeshFile reads
  std::string part;       ///< part name inside the file; "" draws every part of the file
  Eigen::Isometry3d pose_W = Eigen::Isometry3d::Identity();  ///< file frame -> W
  Eigen::Vector3f rgb = Eigen::Vector3f(0.7f, 0.7f, 0.7f);   ///< linear colour, each in [0, 1]
  /// Opacity in (0, 1]. Below 1 the mesh is blended over the finished opaque scene (after the sky)
  /// and casts no shadow: the blur disc a spinning rotor sweeps.
  float alpha = 1.0f;
  /// Large static scenery (the tree): drawn with the ground, single-sampled, so that multisampling
  /// is paid only over the screen rectangle of the other meshes.
  bool scenery = false;
};

/// A mesh the renderer builds itself: the unit cube [-0.5, 0.5]^3, one part "box". A MeshInstance
/// of it may scale it through pose_W's linear part (rotation * diag(size)).
inline constexpr const char* kUnitBoxMesh = "builtin:unit_box";

/// Meshes the renderer builds itself for the video's kerf, one part "kerf": what a straight cut
/// entering a disc of unit radius from -x removes when it is `fraction` of the diameter deep, the
/// circular segment x <= 2 fraction - 1 of the disc x^2 + y^2 <= 1, as a slab z in [-0.5, 0.5]. A
/// MeshInstance scales it through pose_W's linear part (rotation * diag(radius, radius, thickness)).
/// The fraction is clamped to [0, 1] and kept to 1/1000 (one mesh per step, built on first use).
inline constexpr const char* kKerfMeshPrefix = "builtin:kerf_segment:";
inline std::string kerfMeshPath(double fraction) {
  const double f = fraction > 0.0 ? (fraction < 1.0 ? fraction : 1.0) : 0.0;  // NaN -> 0
  return kKerfMeshPrefix + std::to_string(static_cast<int>(f * 1000.0 + 0.5));
}

struct Snapshot {
  double t_s = 0;
  std::vector<MeshInstance> objects;
  Eigen::Vector3d focus_W_m = Eigen::Vector3d::Zero();  ///< robot CoM, for the cameras
  double robot_yaw_rad = 0;                             ///< robot heading about W z
  /// Where the work is: the cut point of the branch flown to or cut; without one, the robot's own
  /// tool point.
  Eigen::Vector3d cut_point_W_m = Eigen::Vector3d::Zero();
  /// The robot's own tool point (the saw's contact point), wherever the robot is.
  Eigen::Vector3d tool_W_m = Eigen::Vector3d::Zero();
  /// The centres of the pieces cut free so far, the latest last (the video follows it as it falls).
  std::vector<Eigen::Vector3d> free_pieces_W_m;
};

}  // namespace skyprune::render
