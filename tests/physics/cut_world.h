// The whole cut world the runs step, for physics tests: airframe, saw blade on its hinge, tree and
// branch, with the shipped meshes and the groups and masks the runs use.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "physics/saw_body.h"
#include "physics/tree.h"
#include "physics/world.h"

namespace skyprune::physics::test_support {

constexpr double kAirframeMass_kg = 9.0;

/// The default tree's branch up_m along its axis: the point on the axis, the tapered diameter
/// there, and the section's near edge from the axis along x in the horizontal plane through that
/// point (the leaning branch's section there is an ellipse: D / (2 cos lean)).
struct BranchSection {
  Eigen::Vector3d axis_point_W_m;
  double diameter_m;
  double half_width_x_m;
};
inline BranchSection defaultBranchSection(double up_m) {
  const TreeParams t;
  const Eigen::Vector3d axis(std::sin(t.lean_rad), 0.0, std::cos(t.lean_rad));
  const double D = t.branch_diameter_m + (t.branch_tip_diameter_m - t.branch_diameter_m) * up_m / t.branch_length_m;
  return {t.base_W_m + up_m * axis, D, D / (2.0 * std::cos(t.lean_rad))};
}

struct CutWorld {
  World world;
  std::filesystem::path mesh_dir;
  std::unique_ptr<SawBody> saw;
  std::unique_ptr<Tree> tree;

  /// The airframe at the given pose and velocity; the tree's default layout: trunk axis at
  /// x = 1.8 m, limb at z = 1.95 m, branch from (1, 0, 2) upwards. `name` keeps the generated
  /// meshes of concurrent tests apart.
  /// `saw_params`: the blade's (its mesh the shipped blade's when not given).
  CutWorld(const WorldParams& params, const Eigen::Vector3d& p_WB_m, const Eigen::Quaterniond& q_WB,
           const Eigen::Vector3d& v_W_mps, const std::string& name, SawBodyParams saw_params = {})
      : world(params), mesh_dir(std::filesystem::temp_directory_path() / ("skyprune_cut_world_" + name)) {
    BodyState s;
    s.p_WB_m = p_WB_m;
    s.q_WB = q_WB;
    s.v_WB_W_mps = v_W_mps;
    world.addAirframe({kAirframeMass_kg, Eigen::Vector3d(0.45, 0.80, 1.20),
                       std::string(SKYPRUNE_SOURCE_DIR) + "/assets/meshes/airframe.obj"},
                      s);
    if (saw_params.mesh_path.empty()) saw_params.mesh_path = std::string(SKYPRUNE_SOURCE_DIR) + "/assets/meshes/saw_blade.obj";
    saw = std::make_unique<SawBody>(world, saw_params);
    TreeParams tp;
    tp.mesh_dir = mesh_dir.string();
    tree = std::make_unique<Tree>(world, tp);
  }
  ~CutWorld() {
    tree.reset();
    saw.reset();
    std::error_code ignored;
    std::filesystem::remove_all(mesh_dir, ignored);
  }
  CutWorld(const CutWorld&) = delete;
  CutWorld& operator=(const CutWorld&) = delete;
};

}  // namespace skyprune::physics::test_support
