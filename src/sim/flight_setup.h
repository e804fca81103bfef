// The flight stack of a scenario: its config from the scenario's sections and the robot file, and
// its attitude law (built in, a plugin, or one the caller brings).
#pragma once

#include "control/flight_stack.h"
#include "sim/config.h"
#include "sim/robot_geometry.h"

#include <memory>

namespace skyprune::sim {

/// Whether the scenario's robot carries its saw (cut missions and pruning jobs build the blade).
bool carriesSaw(const Scenario& s);
/// The nominal body the controllers fly in scenario s: the airframe, with the blade when it carries one.
inline NominalBody nominalBody(const Scenario& s) { return nominalBody(s.robot, carriesSaw(s)); }

/// The flight stack's config for scenario s at control period control_dt_s. rest_z_m: the CoM's
/// height where the robot rests on the ground (its skids on it), for the land detector of a robot
/// that starts on the ground: it counts as landed until the position reading is 10 cm above that.
control::FlightStackConfig flightStackConfig(const Scenario& s, double control_dt_s, double rest_z_m);

/// The scenario's attitude law: nftsm, mpc, pid or the plugin of controller.plugin.
std::unique_ptr<control::AttitudeController> makeAttitudeController(const Scenario& s);

/// The flight stack flying `law`, or the scenario's own law when law is empty.
std::unique_ptr<control::FlightStack> makeFlightStack(const Scenario& s, double control_dt_s, double rest_z_m,
                                                      std::unique_ptr<control::AttitudeController> law = {});

/// Where a hover or path mission wants the robot at t_s (cut missions have their own sequencer).
struct MissionPoint {
  Eigen::Vector3d p_W_m, v_W_mps;
  bool moving = false;  ///< on the straight path, between its ends
};
/// path: the straight path of a path mission (else the hover point throughout).
MissionPoint missionPoint(const MissionConfig& m, double t_s, bool path);

}  // namespace skyprune::sim
