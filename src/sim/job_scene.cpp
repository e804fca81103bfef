#include "sim/job_scene.h"

#include "assets/mesh.h"
#include "cutting/branch_section.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace skyprune::sim {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
/// The limb's diameter (physics::TreeParams' default) and how far the trunk rises above a base.
constexpr double kLimbDiameter_m = 0.10;
constexpr double kTrunkAboveBase_m = 1.5;

/// The farthest point of the airframe's mesh and of the saw's rim from the CoM.
double robotRadius_m(const Scenario& s) {
  double r = 0.0;
  for (const assets::MeshPart& part : assets::loadMeshFile(s.robot.mesh)) {
    for (const Eigen::Vector3d& v : part.vertices_m) r = std::max(r, v.norm());
  }
  for (const SawConfig& saw : s.robot.saws) r = std::max(r, saw.blade_centre_m.norm() + saw.blade.blade_radius_m);
  return r;
}
}  // namespace

Scenario withGeneratedBranches(const Scenario& s) {
  Scenario j = s;
  const TreeGeneratorConfig& g = s.tree.generator;
  if (g.branches > 0) j.tree.trunk_diameter_m = g.trunk_diameter_m;
  for (const GeneratedBranch& gb : generateBranches(g)) {
    TreeBranchConfig b;
    b.diameter_m = gb.diameter_m;
    b.species = g.species;
    b.species_where = g.species_where;
    b.height_m = gb.height_m;
    b.azimuth_deg = gb.azimuth_deg;
    b.lean_deg = gb.lean_deg;
    b.cut_height_m = 0.5 * cutting::allometricLength_m(gb.diameter_m);
    j.tree.branches.push_back(b);
  }
  j.tree.generator.branches = 0;
  return j;
}

JobTarget jobTarget(const Scenario& s, std::size_t i) {
  const TreeConfig& tree = s.tree;
  const Eigen::Vector3d axis_base(tree.trunk_base_m.x(), tree.trunk_base_m.y(), tree.trunk_base_m.z());
  const TreeBranchConfig& b = tree.branches[i];
  JobTarget t;
  t.branch = static_cast<int>(i);
  const double az = b.azimuth_deg * kDegToRad;
  t.branch_yaw_rad = std::remainder(az + M_PI, 2.0 * M_PI);
  t.yaw_rad = b.approach_offset_rad ? std::remainder(t.branch_yaw_rad + *b.approach_offset_rad, 2.0 * M_PI)
                                    : t.branch_yaw_rad;
  t.R_WT = Eigen::AngleAxisd(t.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d R_WL = Eigen::AngleAxisd(t.branch_yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.base_W_m = axis_base + tree.limb_length_m * Eigen::Vector3d(std::cos(az), std::sin(az), 0.0) +
               Eigen::Vector3d(0.0, 0.0, b.height_m);
  t.local = s;
  t.local.tree.branches.clear();
  BranchConfig& lb = t.local.branch;
  lb.diameter_m = b.diameter_m;
  lb.species = b.species;
  lb.length_m = b.length_m;
  lb.mass_kg = b.mass_kg;
  lb.tip_diameter_m = b.tip_diameter_m;
  lb.lean_deg = b.lean_deg;
  lb.cut_height_m = b.cut_height_m;
  lb.base_m = t.R_WT.transpose() * t.base_W_m;
  lb.mesh = b.mesh;
  t.local.mission.branch_position_error_m = t.R_WT.transpose() * s.mission.branch_position_error_m;
  t.geometry_T = cutGeometry(t.local);
  const double lean = b.lean_deg * kDegToRad;
  const Eigen::Vector3d axis_W = R_WL * Eigen::Vector3d(std::sin(lean), 0.0, std::cos(lean));
  if (b.approach_offset_rad) {
    // cutGeometry leans the branch about T's y; it leans about its own: the cut point and the
    // stand-off from where the branch is.
    const double length_m = t.geometry_T.branch_length_m;
    const double d_cut_m = b.diameter_m + (t.geometry_T.tip_diameter_m - b.diameter_m) * b.cut_height_m / length_m;
    t.geometry_T.cut_point_W_m = t.R_WT.transpose() * (t.base_W_m + b.cut_height_m * axis_W);
    t.geometry_T.standoff_p_W_m = standoffForCut(t.local, t.geometry_T.cut_point_W_m, d_cut_m);
  }
  t.standoff_W_m = t.R_WT * t.geometry_T.standoff_p_W_m;
  t.approach_W_m = t.R_WT * (t.geometry_T.standoff_p_W_m - Eigen::Vector3d(kApproach_m, 0.0, 0.0));
  t.cut_point_W_m = t.R_WT * t.geometry_T.cut_point_W_m;
  t.advance_end_W_m =
      t.R_WT * (t.geometry_T.standoff_p_W_m + Eigen::Vector3d(s.mission.standoff_m + b.diameter_m + 0.05, 0.0, 0.0));
  t.tip_W_m = t.base_W_m + axis_W * t.geometry_T.branch_length_m;
  return t;
}

Eigen::Vector3d entryPoint(const RouteWorld& w, const JobTarget& t) {
  // |A - c - d h| = R in the horizontal plane, d >= 0 (h the heading).
  const Eigen::Vector2d q = t.approach_W_m.head<2>() - w.centre_xy_m;
  const Eigen::Vector2d h = t.R_WT.col(0).head<2>().normalized();
  const double qh = q.dot(h), c = q.squaredNorm() - w.ring_radius_m * w.ring_radius_m;
  if (c >= 0.0) return t.approach_W_m;
  const double d = qh + std::sqrt(qh * qh - c);
  return {t.approach_W_m.x() - d * h.x(), t.approach_W_m.y() - d * h.y(), t.approach_W_m.z()};
}

std::vector<Eigen::Vector3d> approachPath(const JobTarget& t) {
  return {t.entry_W_m.value_or(t.approach_W_m), t.approach_W_m, t.standoff_W_m, t.advance_end_W_m};
}

RobotHull robotHull(const Scenario& s) {
  RobotHull h;
  for (const assets::MeshPart& part : assets::loadMeshFile(s.robot.mesh)) h.parts.push_back(hullPart(part.vertices_m));
  for (const SawConfig& saw : s.robot.saws) {
    RobotHull::Part blade;
    blade.disc = true;
    blade.centre_B_m = saw.blade_centre_m;
    blade.radius_m = saw.blade.blade_radius_m;
    blade.half_height_m = saw.blade.kerf_m / 2.0;
    blade.bound_m = std::hypot(blade.radius_m, blade.half_height_m);
    h.parts.push_back(blade);
  }
  for (const RobotHull::Part& p : h.parts) h.radius_m = std::max(h.radius_m, p.centre_B_m.norm() + p.bound_m);
  return h;
}

JobGeometry jobGeometry(const Scenario& s) {
  JobGeometry g;
  g.robot_radius_m = robotRadius_m(s);
  g.hull = robotHull(s);
  const TreeConfig& tree = s.tree;
  const Eigen::Vector3d axis_base(tree.trunk_base_m.x(), tree.trunk_base_m.y(), tree.trunk_base_m.z());
  const double keep_tree_m = g.robot_radius_m + s.mission.transit_margin_m;
  double reach_m = tree.trunk_diameter_m / 2.0, top_m = 0.0;
  for (std::size_t i = 0; i < tree.branches.size(); ++i) {
    const TreeBranchConfig& b = tree.branches[i];
    JobTarget t = jobTarget(s, i);
    for (const Eigen::Vector3d& p : {t.base_W_m, t.tip_W_m}) {
      reach_m = std::max(reach_m, (p - axis_base).head<2>().norm() + b.diameter_m / 2.0);
    }
    top_m = std::max(top_m, b.height_m);
    // The route keeps clear of the branch and its limb (but near its own, at its stand-off).
    const Eigen::Vector3d limb_end = axis_base + Eigen::Vector3d(0.0, 0.0, b.height_m - kLimbDiameter_m / 2.0);
    g.route_world.obstacles.push_back({t.base_W_m, t.tip_W_m, b.diameter_m / 2.0, keep_tree_m, t.branch});
    g.route_world.obstacles.push_back({t.base_W_m - Eigen::Vector3d(0.0, 0.0, kLimbDiameter_m / 2.0), limb_end,
                                       kLimbDiameter_m / 2.0, keep_tree_m, t.branch});
    g.targets.push_back(std::move(t));
  }
  g.route_world.obstacles.push_back({axis_base, axis_base + Eigen::Vector3d(0.0, 0.0, top_m + kTrunkAboveBase_m),
                                     tree.trunk_diameter_m / 2.0, keep_tree_m, -1});
  const std::vector<Eigen::Vector3d>& line = s.power_line.points_m;
  for (std::size_t i = 1; i < line.size(); ++i) {
    g.route_world.obstacles.push_back({line[i - 1], line[i], 0.0,
                                       s.power_line.clearance_m + g.robot_radius_m + s.mission.transit_margin_m, -1,
                                       s.power_line.clearance_m});
  }
  g.route_world.centre_xy_m = axis_base.head<2>();
  // The ring is flown as chords: their sag (under 1 cm at the default step) and a little more.
  g.route_world.ring_radius_m = reach_m + keep_tree_m + 0.1;
  g.route_world.min_altitude_m = 1.0;
  for (std::size_t i = 0; i < tree.branches.size(); ++i) {
    if (tree.branches[i].approach_offset_rad) g.targets[i].entry_W_m = entryPoint(g.route_world, g.targets[i]);
  }
  return g;
}

JobScene buildJobScene(physics::World& world, const Scenario& s, const std::filesystem::path& mesh_dir) {
  JobScene scene;
  scene.geometry = jobGeometry(s);
  scene.saws = addSaws(world, s);
  // One trunk for every branch (the first tree carries it, up to kTrunkAboveBase_m above the highest
  // base: the union of the trunks each branch's tree would have), one limb per branch.
  double top_z_m = -std::numeric_limits<double>::infinity();
  for (const JobTarget& t : scene.geometry.targets) top_z_m = std::max(top_z_m, t.base_W_m.z() + kTrunkAboveBase_m);
  for (const JobTarget& t : scene.geometry.targets) {
    const BranchConfig& b = t.local.branch;
    physics::TreeParams tp;
    tp.base_W_m = t.base_W_m;
    tp.branch_diameter_m = b.diameter_m;
    tp.branch_tip_diameter_m = t.geometry_T.tip_diameter_m;
    tp.branch_length_m = t.geometry_T.branch_length_m;
    tp.branch_mass_kg = t.geometry_T.branch_mass_kg;
    tp.lean_rad = b.lean_deg * kDegToRad;
    tp.yaw_rad = t.branch_yaw_rad;
    tp.trunk_offset_m = s.tree.limb_length_m;
    tp.trunk_diameter_m = s.tree.trunk_diameter_m;
    tp.limb_diameter_m = kLimbDiameter_m;
    tp.mesh_dir = (mesh_dir / ("branch" + std::to_string(t.branch))).string();
    tp.branch_mesh_path = b.mesh;
    tp.joint_at_m = b.cut_height_m;  // the joint that carries the cut section's moment
    tp.tree_index = t.branch;  // what is held to one tree does not collide with another's
    tp.trunk = scene.trees.empty() ? physics::TreeParams::Trunk::Shared : physics::TreeParams::Trunk::None;
    tp.trunk_top_z_m = top_z_m;
    // Static until the cut wakes it (1 cm before the blade reaches the bark): one branch dynamic at
    // a time, the others cost nothing per step.
    tp.static_until_woken = true;
    const cutting::CutEngineParams ep = cutEngineParams(t.local);
    setWoodParams(tp, s, ep);
    scene.trees.push_back(std::make_unique<physics::Tree>(world, tp));
    std::vector<std::unique_ptr<cutting::CutEngine>>& engines = scene.engines.emplace_back();
    for (std::size_t i = 0; i < scene.saws.size(); ++i) {
      engines.push_back(std::make_unique<cutting::CutEngine>(world, *scene.saws[i], *scene.trees.back(),
                                                             i == 0 ? ep : cutEngineParams(t.local, i)));
    }
  }
  scene.line = std::make_unique<physics::LineDistance>(s.power_line.points_m);
  return scene;
}

void settlePieces(JobScene& scene, int live_branch) {
  for (std::size_t i = 0; i < scene.trees.size(); ++i) {
    if (static_cast<int>(i) != live_branch) scene.trees[i]->settlePiece(kSettledPieceSpeed_mps);
  }
}

}  // namespace skyprune::sim
