// The simulated plant of a Simulation (private to src/sim): the Bullet world with the airframe, the
// actuators and the sensors, in creation order (they are destroyed in reverse). The mission's scene
// lives in the mission (sim/missions/mission.h), in the same world.
#pragma once

#include "physics/actuators.h"
#include "physics/aerodynamics.h"
#include "physics/sensors.h"
#include "physics/world.h"
#include "sim/simulation.h"

#include <optional>
#include <vector>

namespace skyprune::sim {

struct Simulation::Plant {
  physics::World world;
  physics::RotorBank rotors;
  physics::DuctPair ducts;
  physics::DragParams drag;
  physics::WindField wind;
  bool has_wind;
  physics::Gyro gyro;
  physics::AttitudeSensor attitude_sensor;
  physics::PositionSensor position_sensor;
  physics::Accelerometer accelerometer;
  /// The contact sensor: the true contact delayed by lag_s (a ring of one flag per physics tick).
  std::vector<unsigned char> contact_ring;  ///< which blades touched (bit i: blade i), 0: none

  /// mission_start_W_m: where the mission starts the airframe (nullopt: the scenario's initial pose).
  Plant(const Scenario& sc, const std::optional<Eigen::Vector3d>& mission_start_W_m);
};

}  // namespace skyprune::sim
