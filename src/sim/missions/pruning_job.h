// mission.type: pruning_job (sim/missions/pruning_job.cpp).
#pragma once

#include "sim/job_mission.h"
#include "sim/job_scene.h"
#include "sim/missions/mission.h"

namespace skyprune::sim {

std::unique_ptr<Mission> makePruningJobMission(const Scenario& s);

/// A pruning job as a mission that builds on it sees it (mission.type clear_corridor): its scene
/// (the trees as they stand, after buildScene) and its sequencer.
class PruningJobMission : public Mission {
 public:
  virtual const JobScene& scene() const = 0;
  virtual const JobMission& sequencer() const = 0;
};
/// A job flying plan's targets and batteries; s (which it keeps a reference to) must outlive it.
std::unique_ptr<PruningJobMission> makePruningJob(const Scenario& s, JobPlan plan);

}  // namespace skyprune::sim
