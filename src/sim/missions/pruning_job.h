// mission.type: pruning_job (sim/missions/pruning_job.cpp).
#pragma once

#include "sim/missions/mission.h"

namespace skyprune::sim {

std::unique_ptr<Mission> makePruningJobMission(const Scenario& s);

}  // namespace skyprune::sim
