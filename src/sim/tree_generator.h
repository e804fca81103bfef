// A tree of many branches for a scenario (tree.generator): branches placed on one trunk by a seed,
// their sizes from documented allometry (docs/model.md, "Generated trees"). Pure: no Bullet, no
// YAML. The scenario turns each generated branch into a tree.branches entry, so that generated and
// listed branches are the same bodies, cut by the same model.
#pragma once

#include "common/config_fields.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace skyprune::sim {

/// The generator's keys (tree.generator). branches == 0: no generated branches.
struct TreeGeneratorConfig {
  std::string species = "eucalyptus";    ///< of every generated branch: a name in the species table
  std::string species_where;             ///< where species was set ("file:line"; "" for the default)
  double trunk_height_m = 8.0;           ///< the trunk's top: branches leave it below
  double trunk_diameter_m = 0.14;        ///< where the branches leave it (the whole trunk in the scene)
  int branches = 0;                      ///< how many
  Eigen::Vector2d height_range_m{2.0, 6.0};     ///< [low, high] of the branches' bases above the ground
  Eigen::Vector2d azimuths_deg{-180.0, 180.0};  ///< [low, high] of their directions from the trunk axis
  /// [low, high] of their elevation above the horizontal, outwards from the trunk (90: upright; 45:
  /// leaning 45 degrees away from the trunk; above 90 towards it).
  Eigen::Vector2d elevations_deg{55.0, 85.0};
  /// Each branch's share of the trunk's section is (1 + spread u)^2 with u uniform in [-1, 1],
  /// normalised so that the shares sum to the trunk's section (Leonardo's rule). Assumed.
  double diameter_spread = 0.2;
  std::uint64_t seed = 1;                ///< the same seed places the same branches
  template <class V> void fields(V& v) {
    v.tableName("species", species, &species_where);
    v.field("trunk_height_m", trunk_height_m, Range::closed(1.0, 60.0));
    v.field("trunk_diameter_m", trunk_diameter_m, Range::closed(0.02, 3.0));
    v.field("branches", branches, 0, 500);
    v.field("height_range_m", height_range_m, Range::closed(0.3, 60.0));
    v.field("azimuths_deg", azimuths_deg, Range::closed(-360.0, 360.0));
    v.field("elevations_deg", elevations_deg, Range::closed(45.0, 135.0));
    v.field("diameter_spread", diameter_spread, Range::closed(0.0, 0.9));
    v.field("seed", seed);
  }
};

/// One generated branch: what a tree.branches entry needs (its length and mass are left to the
/// allometry of docs/model.md section 9, its cut to the mission).
struct GeneratedBranch {
  double diameter_m = 0.0;   ///< at its base
  double height_m = 0.0;     ///< its base above the ground
  double azimuth_deg = 0.0;  ///< from the trunk axis to its base
  double lean_deg = 0.0;     ///< from vertical, positive towards the trunk (tree.branches' sense)
};

/// The branches of g, lowest first; the same config gives the same branches bit for bit. Diameters:
/// the sum of the branches' squared diameters is the trunk's (Leonardo's rule, area preserving);
/// heights stratified over height_range_m (one in each of `branches` equal bands, uniform within
/// it); azimuths and elevations uniform over their ranges.
std::vector<GeneratedBranch> generateBranches(const TreeGeneratorConfig& g);

/// Throws std::invalid_argument naming the key (tree.generator.*) when a range is empty or reversed,
/// or the heights reach above the trunk.
void validateGenerator(const TreeGeneratorConfig& g);

}  // namespace skyprune::sim
