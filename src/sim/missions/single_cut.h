// mission.type: cut (sim/missions/single_cut.cpp).
#pragma once

#include "sim/missions/mission.h"

namespace skyprune::sim {

std::unique_ptr<Mission> makeSingleCutMission(const Scenario& s);

}  // namespace skyprune::sim
