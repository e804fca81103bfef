#include "sim/scene_snapshot.h"

#include <algorithm>
#include <cmath>

namespace skyprune::sim {

/// The blade and its marks at the hinge's angle (Bullet integrates the spin); returns the blade's pose.
Eigen::Isometry3d addSaw(render::Snapshot& snap, const SawConfig& saw, const physics::SawBody& body) {
  const Eigen::Isometry3d T_W_blade = body.pose_W();
  snap.objects.push_back({saw.blade_mesh, "", T_W_blade, {0.85f, 0.85f, 0.90f}});
  if (!saw.blade_marks_mesh.empty()) {
    snap.objects.push_back({saw.blade_marks_mesh, "teeth", T_W_blade, {0.30f, 0.30f, 0.32f}});
    snap.objects.push_back({saw.blade_marks_mesh, "stripe", T_W_blade, {0.90f, 0.55f, 0.05f}});
    snap.objects.push_back({saw.blade_marks_mesh, "nut", T_W_blade, {0.20f, 0.20f, 0.22f}});
  }
  return T_W_blade;
}

/// A tree's fixed part (trunk and limb) and its branch pieces where Bullet has them.
void addTree(render::Snapshot& snap, const physics::Tree& tree) {
  snap.objects.push_back({tree.staticMeshPath(), "", Eigen::Isometry3d::Identity(), {0.40f, 0.28f, 0.18f}, 1.0f, true});
  for (const physics::BranchPiece& piece : tree.pieces()) {
    snap.objects.push_back({piece.mesh_path, "", piece.mesh_pose_W, {0.45f, 0.33f, 0.20f}});
    if (piece.name == "free") snap.free_pieces_W_m.push_back(piece.p_W_m);
  }
}

namespace {

// The unit disc slab (the kerf mesh cut full depth) as a cylinder of `radius_m` from a to b.
render::MeshInstance cylinder(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W, double radius_m,
                              const Eigen::Vector3f& rgb, float alpha) {
  const Eigen::Vector3d axis = b_W - a_W;
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis.normalized()).toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R * Eigen::Vector3d(radius_m, radius_m, axis.norm()).asDiagonal();
  T.translation() = 0.5 * (a_W + b_W);
  render::MeshInstance m{render::kerfMeshPath(1.0), "kerf", T, rgb, alpha, true};
  return m;
}

}  // namespace

void addPowerLine(render::Snapshot& snap, const PowerLineConfig& line) {
  const std::vector<Eigen::Vector3d>& p = line.points_m;
  if (p.size() < 2) return;
  constexpr double kConductorDrawn_m = 0.02, kPoleHalfWidth_m = 0.12;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    if ((p[i + 1] - p[i]).norm() < 1e-6) continue;
    snap.objects.push_back(cylinder(p[i], p[i + 1], kConductorDrawn_m, {0.12f, 0.12f, 0.13f}, 1.0f));
    if (line.clearance_m > 0) {
      snap.objects.push_back(cylinder(p[i], p[i + 1], line.clearance_m, {0.95f, 0.75f, 0.15f}, 0.16f));
    }
  }
  for (const Eigen::Vector3d& q : p) {
    if (q.z() <= 0) continue;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Vector3d(2 * kPoleHalfWidth_m, 2 * kPoleHalfWidth_m, q.z()).asDiagonal();
    T.translation() = Eigen::Vector3d(q.x(), q.y(), 0.5 * q.z());
    snap.objects.push_back({render::kUnitBoxMesh, "box", T, {0.35f, 0.26f, 0.18f}, 1.0f, true});
  }
}

void addKerf(render::Snapshot& snap, const cutting::CutStatus& cs, const physics::Tree& tree,
             const physics::SawBody& saw, double kerf_m) {
  // In the blade's plane, from the branch's near side (where the axis meets the plane, seen from the
  // blade's centre) to the depth reached: the segment of the branch's section that a straight cut
  // that deep removes. Drawn as a dark slab 1 mm proud of the bark, so that it reads on the bark as
  // a notch above and below the blade; wider than the kerf (2 mm, a pixel of the default view at
  // 720p): 6 mm, or three kerfs if wider.
  if (cs.depth_m <= 0.0 || cs.separated() || cs.diameter_m <= 0.0) return;
  const Eigen::Vector3d centre_W = saw.centre_W(), normal_W = saw.axis_W().normalized();
  const Eigen::Vector3d o_W = tree.axisOrigin_W(), d_W = tree.axisDirection_W();
  const double denom = d_W.dot(normal_W);
  if (std::abs(denom) <= 1e-6) return;
  const Eigen::Vector3d axis_in_plane_W = o_W + ((centre_W - o_W).dot(normal_W) / denom) * d_W;
  const Eigen::Vector3d to_axis = axis_in_plane_W - centre_W;
  if (to_axis.norm() <= 1e-6) return;
  const Eigen::Vector3d feed_W = to_axis.normalized();
  const double r = 0.5 * cs.diameter_m, radius = r + 1.0e-3;
  const double floor_fraction = 0.5 * (radius - r + std::min(cs.depth_m, cs.diameter_m)) / radius;
  const double thickness = std::max(12.0e-3, 6.0 * kerf_m);
  Eigen::Matrix3d frame;
  frame << feed_W, normal_W.cross(feed_W), normal_W;
  Eigen::Isometry3d T_kerf = Eigen::Isometry3d::Identity();
  T_kerf.linear() = frame * Eigen::Vector3d(radius, radius, thickness).asDiagonal();
  T_kerf.translation() = axis_in_plane_W;
  snap.objects.push_back({render::kerfMeshPath(floor_fraction), "kerf", T_kerf, {0.035f, 0.025f, 0.02f}});
}

}  // namespace skyprune::sim
