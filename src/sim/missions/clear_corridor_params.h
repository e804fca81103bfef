// The keys clearing a corridor adds to a pruning job's (mission.type clear_corridor), under
// `mission:`: the batteries the crew brings.
#pragma once

#include "common/config_fields.h"

namespace skyprune::sim {

struct CorridorMissionParams {
  /// Fresh batteries at the start point: when the battery check says the next target and the way
  /// home do not fit, the robot flies home, takes one (hovering there swap_time_s) and goes on.
  int battery_swaps = 2;
  double swap_time_s = 60.0;  ///< a crew's battery change (assumed, docs/model.md)
  template <class V> void fields(V& v) {
    v.field("battery_swaps", battery_swaps, 0, 100);
    v.field("swap_time_s", swap_time_s, Range::closed(0.0, 3600.0));
  }
};

}  // namespace skyprune::sim
