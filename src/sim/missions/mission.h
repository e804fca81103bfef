// A mission type: one class behind this interface, registered by its `mission.type` name in
// sim/missions/registry.cpp (docs/reference.md, "Writing a mission"). The simulation's loop
// (sim/simulation.h) knows no mission by name: each tick it asks the mission, at fixed points,
//   build:         startPosition_W_m (before the airframe is placed), buildScene (after)
//   control tick:  plan -> [the flight stack] -> afterControl -> phaseName, fillSample
//   physics tick:  beforeStep -> [Bullet's step] -> afterStep -> [the airframe's checks] -> watch
//   the run's end: report (the summary's numbers), addSummary (its own section)
// A mission sees what the flight computer would (readings, the lagged contact sensor, its saw's
// state); only its scene and its checks (watch) look at the truth.
#pragma once

#include "control/flight_stack.h"
#include "cutting/cut_engine.h"
#include "physics/actuators.h"
#include "physics/world.h"
#include "render/snapshot.h"
#include "sim/config.h"
#include "sim/config_io.h"
#include "sim/pose_body.h"
#include "sim/telemetry.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace skyprune::sim {

struct SimulationState;
struct RunResult;

/// A control tick as the mission plans it.
struct MissionTick {
  double t_s;                               ///< tick * dt
  double dt_s;                              ///< the control period
  const control::FlightReadings& readings;  ///< this tick's sensor readings
  const control::FlightCommands& last;      ///< what the flight stack commanded at the last control tick
  double gravity_mps2;                      ///< the gravity the flight computer knows
  bool contact_sensed;                      ///< the contact sensor, after its lag
};

/// The accelerometer reading in W as the flight computer turns it: by the attitude reading, less
/// the gravity it knows.
Eigen::Vector3d accelReading_W_mps2(const MissionTick& tick);
/// The attitude reading's pitch (ZYX), rad.
double readingPitch_rad(const MissionTick& tick);

/// What a mission's plan asks of the loop besides the flight targets.
struct MissionRequest {
  /// Its reference moves (a path, an advance, a transit): the telemetry's "path" and the
  /// takeoff detector read it.
  bool path_moving = false;
  /// A new target or blade: the contact sensor starts clear (its lag ring is emptied).
  bool restart_contact_sensor = false;
};

/// What the telemetry's phase name may depend on beyond the mission's own state.
struct PhaseContext {
  bool airborne;                        ///< left the ground (or started in the air)
  const physics::BodyState& truth;
  const control::FlightTargets& targets;
  bool path_moving;
};

/// The plant as a mission's checks see it after a physics step.
struct MissionWatch {
  double t_s;                        ///< the end of the step just taken
  double dt_s;                       ///< the physics step
  bool control_tick;                 ///< the next tick is a control tick (checks that run at its rate)
  const physics::World& world;
  const physics::RotorBank& rotors;  ///< as they ran through the step
  const physics::DuctPair& ducts;
};

class Mission {
 public:
  virtual ~Mission() = default;

  // ---- build
  /// Where the robot's centre of mass starts, when the mission decides it (a cut starts at its
  /// stand-off); nullopt: the scenario's `initial` section.
  virtual std::optional<Eigen::Vector3d> startPosition_W_m() const { return std::nullopt; }
  /// Adds the mission's bodies (tree, saw, ...) to the world, which holds the airframe already.
  /// Meshes it generates go into mesh_dir.
  virtual void buildScene(physics::World& /*world*/, const std::filesystem::path& /*mesh_dir*/) {}

  // ---- every control tick
  /// The flight stack's targets for this tick, every field set; may turn its saw on or off.
  virtual MissionRequest plan(const MissionTick& tick, control::FlightTargets& targets) = 0;
  /// After the attitude law ran (state holds this tick's truth and readings).
  virtual void afterControl(const SimulationState& /*state*/, const control::FlightCommands& /*cmd*/) {}
  /// The telemetry's `phase` (static storage): a name of kPhaseNames keeps its code there.
  virtual const char* phaseName(const PhaseContext& ctx) const = 0;
  /// The mission's own phase index (its phase enum as int), for Python and plugins; nullopt: none.
  virtual std::optional<int> phaseIndex() const { return std::nullopt; }
  /// In the phase whose attitude is judged as "cutting" (summary.attitude.cutting).
  virtual bool cutting() const { return false; }
  /// The branch (tree.branches index) flown to or cut; -1 none.
  virtual int target() const { return -1; }
  /// Energy drawn from the battery so far, for missions that meter it (Wh).
  virtual double energy_Wh() const { return 0.0; }
  /// Its telemetry columns, appended after the contract's; values through fillSample.
  virtual std::vector<TelemetryColumn> telemetryColumns() const { return {}; }
  virtual void fillSample(TelemetryRow& /*row*/) const {}

  // ---- every physics tick
  virtual void beforeStep(double /*t_s*/, double /*dt_s*/) {}
  /// After Bullet's step: the live blade's true contact, nullopt when no blade is live.
  virtual std::optional<bool> afterStep(double /*t_next_s*/) { return std::nullopt; }
  /// When afterStep said contact: which blades touch (bit i: blade i, never 0), what the contact
  /// sensor passes on for the allocation's pivot (docs/model.md, "Several blades"). Blade 0 unless
  /// a mission with several blades says otherwise.
  virtual unsigned bladesInContact() const { return 1u; }
  /// The mission's own checks after the step (energy, the line): may end the run through state.
  virtual void watch(const MissionWatch& /*w*/, SimulationState& /*state*/) {}
  /// When the mission is over (the run ends then as completed); nullopt: at the scenario's duration.
  virtual std::optional<double> endTime_s() const { return std::nullopt; }

  // ---- outputs
  /// The live blade's cut, for telemetry, the video and controllers; nullptr: none. With several
  /// blades, their cut combined (the contract's cut outputs: sim/cut_scene.h, combinedCutStatus).
  virtual const cutting::CutStatus* cutStatus() const { return nullptr; }
  /// With several blades, each one's cut, blade 0 first; empty with one blade or none.
  virtual std::vector<const cutting::CutStatus*> bladeCutStatuses() const { return {}; }
  /// The scene's render objects for the video (snap holds the airframe, and the robot's own contact
  /// point as its cut point: a mission with a cut point of its own puts it there).
  virtual void addToSnapshot(render::Snapshot& /*snap*/) const {}
  /// The scene's bodies with their poses for the poses file (sim/poses.h), the airframe aside: its
  /// saws, trees and pieces. A body keeps its name for as long as it exists.
  virtual void addPoses(std::vector<PoseBody>& /*out*/) const {}
  /// Whether the position error is a figure of merit (not for attitude tracking).
  virtual bool holdsPosition() const { return true; }
  /// Fills the mission's part of the run's result (cut, job, free piece).
  virtual void report(RunResult& /*result*/) const {}
  /// Adds the mission's own section to summary.json, after the contract's sections.
  virtual void addSummary(nlohmann::ordered_json& /*summary*/, const RunResult& /*result*/) const {}
};

/// The keys a mission type owns under `mission:` besides `type`: read (each checked against its
/// range, any other key an unknown key naming file, line and key) and written to the expanded
/// scenario. Made by missionKeys<Params...>().
struct MissionKeys {
  void (*read)(FieldReader&, MissionConfig&) = nullptr;   ///< nullptr: no keys but type
  void (*write)(FieldWriter&, MissionConfig&) = nullptr;
};

namespace detail {
/// Where a mission's params live: a shipped group is a base of MissionConfig, any other in .own.
template <class P> P& missionParams(MissionConfig& m) {
  if constexpr (std::is_base_of_v<P, MissionConfig>) {
    return m;
  } else {
    return m.own.get<P>();
  }
}
}  // namespace detail

/// The keys of the structs Params, in order: the shipped groups (PointMissionParams,
/// PathMissionParams, CutMissionParams, JobMissionParams) or a struct of a program's own, with
/// defaults and `template <class V> void fields(V&)` like every config section, whose values the
/// mission reads as `s.mission.own.get<P>()`.
template <class... Params> MissionKeys missionKeys() {
  return {[]([[maybe_unused]] FieldReader& v, [[maybe_unused]] MissionConfig& m) {
            (detail::missionParams<Params>(m).fields(v), ...);
          },
          []([[maybe_unused]] FieldWriter& v, [[maybe_unused]] MissionConfig& m) {
            (detail::missionParams<Params>(m).fields(v), ...);
          }};
}

/// A mission type as the registry lists it (sim/missions/registry.cpp).
struct MissionKind {
  const char* name;   ///< mission.type
  std::unique_ptr<Mission> (*make)(const Scenario& s);
  bool carries_saw;   ///< the robot carries its blade: the nominal model includes it, meshes are made
  MissionKeys keys{};  ///< its keys under `mission:` (none but type when left out)
};

/// Every registered mission type, in registration order: the shipped ones, then those a program
/// registered.
const std::vector<MissionKind>& missionKinds();
/// Registers a mission type of a program's own (before loading scenarios that name it); throws
/// std::invalid_argument for a name already taken or not a lower-case identifier.
void registerMission(const MissionKind& kind);
/// The registered mission type of that name; throws std::invalid_argument naming the known ones.
const MissionKind& missionKind(const std::string& name);
/// The registered names (the choices of mission.type).
std::vector<std::string> missionTypeNames();

/// The feed-forward acceleration of a known body-x force (the ducts' feed thrust) on mass_kg, held
/// level (W, z zeroed): the position loop cancels it rather than integrating it away.
Eigen::Vector3d feedForward_W_mps2(const Eigen::Quaterniond& q_WB, double force_x_N, double mass_kg);
/// The scenario's yaw reference (reference.yaw, from initial.yaw_rad) at t_s into targets.
void referenceYaw(const Scenario& s, double t_s, control::FlightTargets& targets);

}  // namespace skyprune::sim
