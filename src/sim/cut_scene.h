// The scene of a cut mission built from the scenario: tree and branch (allometry of docs/model.md
// section 9 unless the scenario sizes them), the saw body, the cutting engine, and the stand-off
// pose the mission starts from.
#pragma once

#include "cutting/cut_engine.h"
#include "physics/saw_body.h"
#include "physics/tree.h"
#include "physics/world.h"
#include "sim/config.h"
#include "sim/telemetry.h"

#include <filesystem>
#include <memory>
#include <vector>

namespace skyprune::sim {

struct CutGeometry {
  Eigen::Vector3d cut_point_W_m;   ///< branch axis at the cut height
  Eigen::Vector3d standoff_p_W_m;  ///< CoM position while hovering at the stand-off
  double branch_length_m, branch_mass_kg, tip_diameter_m;
};

/// Where things are, from the scenario alone (no Bullet): used for the start pose and the mission.
CutGeometry cutGeometry(const Scenario& s);
/// The CoM's stand-off (W) for a cut at cut_point_W_m of wood diameter_at_cut_m: the blade plane
/// through the cut point, the rim mission.standoff_m off the bark, the robot facing +x.
Eigen::Vector3d standoffForCut(const Scenario& s, const Eigen::Vector3d& cut_point_W_m, double diameter_at_cut_m);

struct CutScene {
  // Declared in creation order, so they go in reverse: the engines (kerf joints), the tree, the saws.
  std::vector<std::unique_ptr<physics::SawBody>> saws;    ///< one per robot.saws entry, blade 0 first
  std::unique_ptr<physics::Tree> tree;
  std::vector<std::unique_ptr<cutting::CutEngine>> engines;  ///< blade i's cut of the branch
  CutGeometry geometry;
};

/// Adds the robot's saws to a world that has the airframe, blade 0 first. Blades on one arm do not
/// collide with one another (they are mounted together; their hubs may share a housing).
std::vector<std::unique_ptr<physics::SawBody>> addSaws(physics::World& world, const Scenario& s);

/// The cut as the contract's single-blade outputs describe it (telemetry's cut columns, summary.cut,
/// the video's HUD, the controllers): blade 0's status, with the cutting and feed forces and the
/// power summed over the blades (the peak force the highest blade's: a mission that sums over
/// time keeps the peak of the sum), the branch's separation
/// (the earliest), and the first failure any blade met. With one blade, its status unchanged.
cutting::CutStatus combinedCutStatus(const std::vector<std::unique_ptr<cutting::CutEngine>>& engines);

/// The per-blade telemetry columns of n blades, appended after the contract's (a mission's own):
/// blade{i}_speed_radps, blade{i}_cut_depth_m, blade{i}_cutting_force_N, blade{i}_contact for i from
/// 0; none for one blade (the contract's columns describe it).
std::vector<TelemetryColumn> bladeColumns(std::size_t n);
/// Their values into row.mission from index `first` on.
void fillBladeColumns(const std::vector<std::unique_ptr<cutting::CutEngine>>& engines, TelemetryRow& row,
                      std::size_t first);

/// Which engines' blades touch their branch now: bit i for engine i (0: none).
unsigned contactMask(const std::vector<std::unique_ptr<cutting::CutEngine>>& engines);

/// After every engine's afterStep: a branch that one blade separated frees the others.
void shareSeparation(const std::vector<std::unique_ptr<cutting::CutEngine>>& engines, double t_s);

/// Builds the scene into a world that already has the airframe. Meshes are written to mesh_dir.
CutScene buildCutScene(physics::World& world, const Scenario& s, const std::filesystem::path& mesh_dir);

/// Saw blade i's body from the robot file (single cuts and pruning jobs alike).
physics::SawBodyParams sawBodyParams(const Scenario& s, std::size_t blade = 0);

/// Blade i's cutting engine's parameters from the robot file, the cutting section and the species.
cutting::CutEngineParams cutEngineParams(const Scenario& s, std::size_t blade = 0);
/// A tree's wood as the scenario and the species give it: friction, modulus, bending (physics.*)
/// and the wind's drag on its segments.
void setWoodParams(physics::TreeParams& tp, const Scenario& s, const cutting::CutEngineParams& ep);

}  // namespace skyprune::sim
