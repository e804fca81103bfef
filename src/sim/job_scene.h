// The scene of a pruning job built from the scenario: one trunk, a limb and a branch per target
// (tree.branches), the robot's saws, a cutting engine per branch and blade, and the power line's distance query, all in
// the one Bullet world of the airframe. Each target is also a single cut in its own frame T (origin
// at W's, turned about +z so that +x_T is the approach, towards the trunk): the cut sequencer and
// the cut's geometry run there unchanged.
#pragma once

#include "cutting/cut_engine.h"
#include "physics/line_distance.h"
#include "physics/saw_body.h"
#include "physics/tree.h"
#include "physics/world.h"
#include "sim/config.h"
#include "sim/cut_scene.h"
#include "sim/job_route.h"

#include <Eigen/Geometry>

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

namespace skyprune::sim {

/// The transit ends this far short of the stand-off (straight out from it), and the robot creeps the
/// rest: a few centimetres from the bark, an overshoot at transit speed would hit the branch.
inline constexpr double kApproach_m = 0.25;
/// Near a target the robot's hull (JobGeometry::hull) keeps this far from the other branches, the
/// trunk and the limbs: the position hold's error in the creep and the cut, a few centimetres
/// (assumed, docs/model.md).
inline constexpr double kHullMargin_m = 0.05;

struct JobTarget {
  int branch = 0;                 ///< index in tree.branches
  Scenario local;                 ///< the scenario as the single cut of this branch, in T
  double yaw_rad = 0.0;           ///< T's heading: the robot faces the trunk (turned by the branch's approach_offset_rad)
  double branch_yaw_rad = 0.0;    ///< the branch's own heading: its limb runs along it to the trunk, its lean about its y
  CutGeometry geometry_T;         ///< the cut's geometry in T
  Eigen::Vector3d base_W_m, tip_W_m, standoff_W_m, cut_point_W_m;
  Eigen::Vector3d approach_W_m;   ///< where the transit ends, kApproach_m straight out from the stand-off
  Eigen::Matrix3d R_WT = Eigen::Matrix3d::Identity();
  /// With an approach_offset_rad: where the robot leaves the transit ring to come in along its
  /// heading to approach_W_m (and goes out again after the cut). Unset: the transit comes straight
  /// in from the ring to the approach point.
  std::optional<Eigen::Vector3d> entry_W_m;
  Eigen::Vector3d advance_end_W_m;  ///< the farthest the cut's advance takes the CoM
};

/// The scenario with tree.generator's branches appended to the listed tree.branches (each cut at
/// half its allometric length until a plan sets it), the generator's trunk diameter the scene's,
/// and tree.generator.branches then 0.
Scenario withGeneratedBranches(const Scenario& s);

/// Target i of the scenario's tree (before the transit's ring is known: no entry point yet).
JobTarget jobTarget(const Scenario& s, std::size_t i);
/// The entry point of t (its approach_offset_rad set) on w's ring: straight back from the approach
/// point along the heading until it meets the ring (the approach point itself when outside it).
Eigen::Vector3d entryPoint(const RouteWorld& w, const JobTarget& t);
/// What the robot flies near a target, as hullPathClear takes it: from the entry point (or the
/// approach point without one) to the approach point, the stand-off and the end of the advance.
std::vector<Eigen::Vector3d> approachPath(const JobTarget& t);

/// Where things are, from the scenario alone (no Bullet): the targets and the transit's world.
struct JobGeometry {
  std::vector<JobTarget> targets;  ///< in tree.branches order
  RouteWorld route_world;
  double robot_radius_m = 0.0;     ///< the airframe's and the saw's reach from the CoM
  RobotHull hull;                  ///< the airframe's collision-mesh parts and the saw blade
};
JobGeometry jobGeometry(const Scenario& s);

struct JobScene {
  // Creation order: the saws, the trees, the engines (kerf joints) go in reverse.
  std::vector<std::unique_ptr<physics::SawBody>> saws;  ///< one per robot.saws entry, blade 0 first
  /// One per branch, in tree.branches order: the first carries the one trunk (TreeParams::Trunk::
  /// Shared), every one its limb and branch. A branch is a static body until its engine wakes it
  /// (1 cm before the blade reaches the bark, or a force on it): then the dynamic body on its fixed
  /// joint that a single cut's branch is, so only the branch being cut is stepped.
  std::vector<std::unique_ptr<physics::Tree>> trees;
  /// engines[b][i]: blade i's cut of branch b (tree.branches order), as a single cut's engines.
  std::vector<std::vector<std::unique_ptr<cutting::CutEngine>>> engines;
  std::unique_ptr<physics::LineDistance> line;
  JobGeometry geometry;
};

/// Builds the scene into a world that already has the airframe; branch i's meshes go to
/// mesh_dir/branch<i>.
JobScene buildJobScene(physics::World& world, const Scenario& s, const std::filesystem::path& mesh_dir);

/// A piece cut off a branch other than `live_branch` (the target flown to now; -1: none) whose
/// centre of mass is slower than this is made static where it lies (physics::Tree::settlePiece).
inline constexpr double kSettledPieceSpeed_mps = 0.25;
/// Called as the job moves on (to its next target or home): the pieces of the targets done with
/// that are nearly still stop costing a step each (one that rolls on the ground would never sleep);
/// one still falling or bouncing is left to the next call.
void settlePieces(JobScene& scene, int live_branch);

}  // namespace skyprune::sim
