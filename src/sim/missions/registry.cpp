// The mission types skyprune knows, by their mission.type names: a new mission is its own files and
// one line here (docs/reference.md, "Writing a mission").
#include "sim/missions/clear_corridor.h"
#include "sim/missions/clear_corridor_params.h"
#include "sim/missions/flight_missions.h"
#include "sim/missions/pruning_job.h"
#include "sim/missions/single_cut.h"
#include "common/frames.h"
#include "sim/reference.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace skyprune::sim {

namespace {

std::vector<MissionKind>& registry() {
  static std::vector<MissionKind> kinds{
      {"tracking", makeTrackingMission, false, missionKeys<PointMissionParams>()},
      {"hover", makeHoverMission, false, missionKeys<PointMissionParams>()},
      {"path", makePathMission, false, missionKeys<PointMissionParams, PathMissionParams>()},
      {"cut", makeSingleCutMission, true, missionKeys<CutMissionParams>()},
      {"pruning_job", makePruningJobMission, true, missionKeys<CutMissionParams, JobMissionParams>()},
      {"clear_corridor", makeClearCorridorMission, true,
       missionKeys<CutMissionParams, JobMissionParams, CorridorMissionParams>()},
  };
  return kinds;
}

}  // namespace

const std::vector<MissionKind>& missionKinds() { return registry(); }

void registerMission(const MissionKind& kind) {
  const std::string name = kind.name != nullptr ? kind.name : "";
  const bool identifier = !name.empty() && std::isalpha(static_cast<unsigned char>(name[0])) != 0 &&
                          std::all_of(name.begin(), name.end(), [](char c) {
                            return std::islower(static_cast<unsigned char>(c)) != 0 ||
                                   std::isdigit(static_cast<unsigned char>(c)) != 0 || c == '_';
                          });
  if (!identifier) throw std::invalid_argument("mission type '" + name + "': expected a lower-case identifier");
  if (kind.make == nullptr) throw std::invalid_argument("mission type '" + name + "': no factory");
  for (const MissionKind& k : registry()) {
    if (name == k.name) throw std::invalid_argument("mission type '" + name + "' is registered already");
  }
  registry().push_back(kind);
}

const MissionKind& missionKind(const std::string& name) {
  for (const MissionKind& k : missionKinds()) {
    if (name == k.name) return k;
  }
  std::string known;
  for (const MissionKind& k : missionKinds()) known += std::string(" ") + k.name;
  throw std::invalid_argument("unknown mission type '" + name + "': expected one of" + known);
}

void readMissionKeys(const std::string& type, FieldReader& v, MissionConfig& m) {
  const MissionKind& kind = missionKind(type);
  v.noteForUnknownKeys("the keys of mission type '" + type + "'");
  if (kind.keys.read != nullptr) kind.keys.read(v, m);
}

void writeMissionKeys(const std::string& type, FieldWriter& v, MissionConfig& m) {
  const MissionKind& kind = missionKind(type);
  if (kind.keys.write != nullptr) kind.keys.write(v, m);
}

std::vector<std::string> missionTypeNames() {
  std::vector<std::string> names;
  for (const MissionKind& k : missionKinds()) names.emplace_back(k.name);
  return names;
}

Eigen::Vector3d feedForward_W_mps2(const Eigen::Quaterniond& q_WB, double force_x_N, double mass_kg) {
  Eigen::Vector3d a = -(q_WB * Eigen::Vector3d(force_x_N, 0.0, 0.0)) / mass_kg;
  a.z() = 0.0;
  return a;
}

Eigen::Vector3d accelReading_W_mps2(const MissionTick& tick) {
  const control::FlightReadings& r = tick.readings;
  return r.q_WB * r.accel_B_mps2 - Eigen::Vector3d(0.0, 0.0, tick.gravity_mps2);
}

double readingPitch_rad(const MissionTick& tick) { return eulerZyxFromQuaternion(tick.readings.q_WB)[1]; }

void referenceYaw(const Scenario& s, double t_s, control::FlightTargets& t) {
  const AxisTarget yaw = evaluateReference(s.reference.yaw, t_s);
  t.yaw_rad = yaw.angle_rad + s.initial.yaw_rad;
  t.yaw_rate_radps = yaw.rate_radps;
  t.yaw_accel_radps2 = yaw.accel_radps2;
}

}  // namespace skyprune::sim
