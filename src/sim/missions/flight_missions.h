// The missions without a saw (sim/missions/flight_missions.cpp).
#pragma once

#include "sim/missions/mission.h"

namespace skyprune::sim {

std::unique_ptr<Mission> makeTrackingMission(const Scenario& s);
std::unique_ptr<Mission> makeHoverMission(const Scenario& s);
std::unique_ptr<Mission> makePathMission(const Scenario& s);

}  // namespace skyprune::sim
