// The simulated plant of a Simulation (private to src/sim): the Bullet world with the airframe, the
// cut scene, the actuators and the sensors, in creation order (they are destroyed in reverse).
#pragma once

#include "physics/actuators.h"
#include "physics/aerodynamics.h"
#include "physics/sensors.h"
#include "physics/world.h"
#include "sim/cut_mission.h"
#include "sim/cut_scene.h"
#include "sim/simulation.h"

#include <optional>
#include <vector>

namespace skyprune::sim {

struct Simulation::Plant {
  physics::World world;
  std::optional<CutScene> scene;
  physics::RotorBank rotors;
  physics::DuctPair ducts;
  physics::DragParams drag;
  physics::WindField wind;
  bool has_wind;
  physics::Gyro gyro;
  physics::AttitudeSensor attitude_sensor;
  physics::PositionSensor position_sensor;
  /// The contact sensor: the true contact delayed by lag_s (a ring of one flag per physics tick).
  std::vector<char> contact_ring;

  Plant(const Scenario& sc, const std::filesystem::path& mesh_dir);
};

/// The mission's sequencer state (cut missions) and what it asked at the last control tick.
struct Simulation::Mission {
  std::optional<CutMission> cut;
  std::optional<CutMission::Output> plan;
};

}  // namespace skyprune::sim
