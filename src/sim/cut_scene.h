// The scene of a cut mission built from the scenario: tree and branch (allometry of docs/model.md
// section 9 unless the scenario sizes them), the saw body, the cutting engine, and the stand-off
// pose the mission starts from.
#pragma once

#include "cutting/cut_engine.h"
#include "physics/saw_body.h"
#include "physics/tree.h"
#include "physics/world.h"
#include "sim/config.h"

#include <filesystem>
#include <memory>

namespace skyprune::sim {

struct CutGeometry {
  Eigen::Vector3d cut_point_W_m;   ///< branch axis at the cut height
  Eigen::Vector3d standoff_p_W_m;  ///< CoM position while hovering at the stand-off
  double branch_length_m, branch_mass_kg, tip_diameter_m;
};

/// Where things are, from the scenario alone (no Bullet): used for the start pose and the mission.
CutGeometry cutGeometry(const Scenario& s);

struct CutScene {
  // Declared in creation order, so they go in reverse: the engine (kerf joint), the tree, the saw.
  std::unique_ptr<physics::SawBody> saw;
  std::unique_ptr<physics::Tree> tree;
  std::unique_ptr<cutting::CutEngine> engine;
  CutGeometry geometry;
};

/// Builds the scene into a world that already has the airframe. Meshes are written to mesh_dir.
CutScene buildCutScene(physics::World& world, const Scenario& s, const std::filesystem::path& mesh_dir);

/// The saw blade's body from the robot file (single cuts and pruning jobs alike).
physics::SawBodyParams sawBodyParams(const Scenario& s);

/// The cutting engine's parameters from the robot file, the cutting section and the species.
cutting::CutEngineParams cutEngineParams(const Scenario& s);

}  // namespace skyprune::sim
