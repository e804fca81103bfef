// mission.type: clear_corridor (sim/missions/clear_corridor.cpp).
#pragma once

#include "sim/corridor_plan.h"
#include "sim/missions/mission.h"

namespace skyprune::sim {

std::unique_ptr<Mission> makeClearCorridorMission(const Scenario& s);

/// The scenario as the job under a corridor flies it: the generated branches appended to the
/// listed ones (tree.branches), the generator's trunk, targets in the order given.
Scenario corridorJobScenario(const Scenario& s);

/// One branch as the corridor's plan judged it.
struct CorridorTarget {
  int branch = -1;              ///< index in the job scenario's tree.branches
  Intrusion before;             ///< into corridor.clearance_m, as planned from the scenario
  CutChoice cut;                ///< the cut point and the saw's verdict
  Eigen::Vector3d cut_point_W_m = Eigen::Vector3d::Zero();
  std::string reason;           ///< empty: flown; else why not (the cut's, the reach's or the fall's)
  FallPath fall;
  /// The approach planned (flown targets): the robot's heading turned this much from facing the
  /// trunk (rad, about +z), and where the blade enters the wood against the branch's bending under
  /// its weight: tension (the kerf opens as it deepens), across, compression (it closes: a pinch
  /// risk, taken only when no other heading is clear), upright (a branch within 1 degree of vertical).
  double approach_offset_rad = 0.0;
  std::string cut_side;
  /// With reason piece_would_fall_through_line_clearance or needs_two_cuts: the two cuts that
  /// would take the branch, the outer one first (planTwoCuts).
  std::optional<TwoCuts> shorter_first;
};

/// The plan for a job scenario (corridorJobScenario): every intruding branch with its cut or its
/// reason, and the flown ones (indices into tree.branches) from the outside in.
struct CorridorPlan {
  std::vector<CorridorTarget> intruding;  ///< in tree.branches order
  std::vector<int> order;                 ///< the branches to cut, in order
  std::vector<BranchAxis> axes;           ///< every branch as planned, in tree.branches order
};
/// Sets each flown target's tree.branches cut_height_m in job; job_s is corridorJobScenario's.
CorridorPlan planCorridor(Scenario& job_s);

}  // namespace skyprune::sim
