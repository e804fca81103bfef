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

std::optional<KerfMark> kerfMark(const cutting::CutStatus& cs, const physics::Tree& tree, const physics::SawBody& saw,
                                 double kerf_m) {
  // In the blade's plane, from the branch's near side (where the axis meets the plane, seen from the
  // blade's centre) to the depth reached: the segment of the branch's section that a straight cut
  // that deep removes. Drawn as a dark slab 1 mm proud of the bark, so that it reads on the bark as
  // a notch above and below the blade; wider than the kerf (2 mm, a pixel of the default view at
  // 720p): 6 mm, or three kerfs if wider.
  if (cs.depth_m <= 0.0 || cs.separated() || cs.diameter_m <= 0.0) return std::nullopt;
  const Eigen::Vector3d centre_W = saw.centre_W(), normal_W = saw.axis_W().normalized();
  const Eigen::Vector3d o_W = tree.axisOrigin_W(), d_W = tree.axisDirection_W();
  const double denom = d_W.dot(normal_W);
  if (std::abs(denom) <= 1e-6) return std::nullopt;
  const Eigen::Vector3d axis_in_plane_W = o_W + ((centre_W - o_W).dot(normal_W) / denom) * d_W;
  const Eigen::Vector3d to_axis = axis_in_plane_W - centre_W;
  if (to_axis.norm() <= 1e-6) return std::nullopt;
  const Eigen::Vector3d feed_W = to_axis.normalized();
  const double r = 0.5 * cs.diameter_m, radius = r + 1.0e-3;
  KerfMark mark;
  mark.fraction = 0.5 * (radius - r + std::min(cs.depth_m, cs.diameter_m)) / radius;
  const double thickness = std::max(12.0e-3, 6.0 * kerf_m);
  Eigen::Matrix3d frame;
  frame << feed_W, normal_W.cross(feed_W), normal_W;
  mark.T_W_kerf.linear() = frame * Eigen::Vector3d(radius, radius, thickness).asDiagonal();
  mark.T_W_kerf.translation() = axis_in_plane_W;
  return mark;
}

void addKerf(render::Snapshot& snap, const cutting::CutStatus& cs, const physics::Tree& tree,
             const physics::SawBody& saw, double kerf_m) {
  if (const std::optional<KerfMark> mark = kerfMark(cs, tree, saw, kerf_m)) {
    snap.objects.push_back({render::kerfMeshPath(mark->fraction), "kerf", mark->T_W_kerf, {0.035f, 0.025f, 0.02f}});
  }
}

void addSnapMarks(render::Snapshot& snap, const KerfMark& mark, const physics::Tree& tree) {
  const physics::BranchPiece* stump = nullptr;
  const physics::BranchPiece* piece = nullptr;
  for (const physics::BranchPiece& p : tree.pieces()) {
    if (p.name == "stump") stump = &p;
    if (p.name == "free") piece = &p;
  }
  // The kerf frame's columns: x towards the far side of the section (the ligament is x > 2f - 1 of
  // the unit disc), y across, z the blade's axis; each scaled (radius, radius, slab thickness).
  const Eigen::Matrix3d L = mark.T_W_kerf.linear();
  const double radius_m = L.col(0).norm();
  const Eigen::Vector3d x_W = L.col(0) / radius_m, y_W = L.col(1) / L.col(1).norm(), z_W = L.col(2).normalized();
  const Eigen::Vector3d o_W = mark.T_W_kerf.translation();
  // Splinters on one face: thin boxes of fresh wood over the ligament, standing `side` along z out of
  // the face, their lengths and places fixed (the same every frame and run).
  const auto splinters = [&](const Eigen::Isometry3d& T_now_sep, double side) {
    constexpr int kCount = 9;
    const double x0 = 2.0 * mark.fraction - 1.0;
    for (int i = 0; i < kCount; ++i) {
      const double u = (i + 0.5) / kCount;                         // across the ligament
      const double x = x0 + (1.0 - x0) * (0.15 + 0.7 * ((i * 5) % kCount + 0.5) / kCount);
      const double half_chord = std::sqrt(std::max(0.0, 1.0 - x * x));
      const double y = (2.0 * u - 1.0) * 0.8 * half_chord;
      const double length_m = 0.008 + 0.016 * (((i * 7) % 5) / 4.0);
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = (Eigen::Matrix3d() << x_W, y_W, z_W).finished() *
                   Eigen::Vector3d(0.0035, 0.0045, length_m).asDiagonal();
      T.translation() = o_W + radius_m * (x * x_W + y * y_W) + side * (0.5 * length_m) * z_W;
      snap.objects.push_back({render::kUnitBoxMesh, "box", T_now_sep * T, {0.86f, 0.74f, 0.52f}});
    }
  };
  const render::MeshInstance notch{render::kerfMeshPath(mark.fraction), "kerf", mark.T_W_kerf, {0.035f, 0.025f, 0.02f}};
  // The stump is static: its face is where the mark was. The splinters stand out of it towards
  // the piece's side of the plane.
  const double stump_side = stump != nullptr && (stump->p_W_m - o_W).dot(z_W) < 0.0 ? 1.0 : -1.0;
  if (stump != nullptr) {
    snap.objects.push_back(notch);
    splinters(Eigen::Isometry3d::Identity(), stump_side);
  }
  if (piece != nullptr) {
    const Eigen::Isometry3d T_now_sep = piece->mesh_pose_W * mark.T_W_piece.inverse();
    render::MeshInstance moved = notch;
    moved.pose_W = T_now_sep * notch.pose_W;
    snap.objects.push_back(moved);
    splinters(T_now_sep, -stump_side);
  }
}

}  // namespace skyprune::sim
