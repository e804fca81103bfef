// The simulated plant of a Simulation (private to src/sim): the Bullet world with the airframe, the
// cut scene, the actuators and the sensors, in creation order (they are destroyed in reverse).
#pragma once

#include "physics/actuators.h"
#include "physics/aerodynamics.h"
#include "physics/sensors.h"
#include "physics/world.h"
#include "sim/cut_mission.h"
#include "sim/cut_scene.h"
#include "sim/energy.h"
#include "sim/job_mission.h"
#include "sim/job_scene.h"
#include "sim/observers.h"
#include "sim/simulation.h"

#include <optional>
#include <vector>

namespace skyprune::sim {

struct Simulation::Plant {
  physics::World world;
  std::optional<CutScene> scene;
  std::optional<JobScene> job;  ///< pruning jobs (in place of scene)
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
  std::optional<JobMission> job;
  double job_plan_yaw_rad = 0.0, job_plan_yaw_rate_radps = 0.0;  ///< the job's heading at the last control tick
  /// What a pruning job has recorded so far, per branch (tree.branches index) and in total.
  struct JobLog {
    int live = -1;  ///< the branch whose cutting engine runs (the last one flown to)
    PowerModel power;
    EnergyMeter<JobMission::kPhaseCount> energy;
    std::vector<EnergyMeter<JobMission::kPhaseCount>> target_energy;
    std::vector<AttitudeAccumulator> cutting;
    std::vector<std::optional<double>> piece_min_m, piece_hit_s;
    std::optional<double> min_line_m, min_line_s, tree_contact_s;
    std::optional<double> piece_contact_s;  ///< the airframe first touched a falling piece
    long tree_contact_samples = 0;
  } job_log;
};

}  // namespace skyprune::sim
