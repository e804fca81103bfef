// The render objects of a mission's scene, with their colours (the video's snapshot): the saw, a
// tree with its pieces as they fall, and the kerf as the cut engine measures it.
#pragma once

#include "cutting/cut_engine.h"
#include "physics/saw_body.h"
#include "physics/tree.h"
#include "render/snapshot.h"
#include "sim/config.h"

#include <optional>

namespace skyprune::sim {

/// The blade and its marks at the hinge's angle (Bullet integrates the spin); returns the blade's pose.
Eigen::Isometry3d addSaw(render::Snapshot& snap, const SawConfig& saw, const physics::SawBody& body);

/// A tree's fixed part (trunk and limb) and its branch pieces where Bullet has them; the pieces cut
/// free go to snap.free_pieces_W_m too.
void addTree(render::Snapshot& snap, const physics::Tree& tree);

/// The power line as drawn: each span's conductor (drawn 4 cm thick so that it reads from a few
/// metres; the physics' line is the polyline itself), its clearance as a translucent tube of that
/// radius round it, and a pole under each point. Nothing for a line of fewer than two points.
void addPowerLine(render::Snapshot& snap, const PowerLineConfig& line);

/// Where the kerf was drawn, for what a separation leaves: its slab's pose in W (kerfMeshPath's
/// unit segment scaled to the branch), how deep it was (its fraction of the diameter), and the free
/// piece's pose then, so that the piece's marks move with it.
struct KerfMark {
  Eigen::Isometry3d T_W_kerf = Eigen::Isometry3d::Identity();
  double fraction = 0.0;
  Eigen::Isometry3d T_W_piece = Eigen::Isometry3d::Identity();  ///< set at the separation
};

/// The kerf's slab while the blade is in the wood; nothing otherwise.
std::optional<KerfMark> kerfMark(const cutting::CutStatus& cs, const physics::Tree& tree, const physics::SawBody& saw,
                                 double kerf_m);

/// What a snap leaves on both faces: the kerf's notch as far as the saw cut, and over the rest of
/// the section (the ligament that broke) splinters of fresh wood standing out of each face, so that
/// a snap at 85 % depth does not look like a clean cut. Drawn on the stump where the mark was and on
/// the free piece as it has moved since.
void addSnapMarks(render::Snapshot& snap, const KerfMark& mark, const physics::Tree& tree);

/// The kerf while the blade is in the wood (nothing otherwise).
void addKerf(render::Snapshot& snap, const cutting::CutStatus& cs, const physics::Tree& tree,
             const physics::SawBody& saw, double kerf_m);

}  // namespace skyprune::sim
