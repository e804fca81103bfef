// mission.type: pruning_job. The targets of tree.branches in turn (sim/job_mission.h is its
// sequencer, sim/job_scene.h its scene): only the engines of the branch flown to (one per blade) drive
// the saws and work the wood, as a single cut's do. Its checks meter the battery (energy per phase and per target), and watch the
// line (the robot's and each falling piece's distance) and the tree (the airframe's contacts).
#include "sim/poses.h"
#include "sim/missions/pruning_job.h"

#include "sim/energy.h"
#include "sim/job_mission.h"
#include "sim/job_scene.h"
#include "sim/observers.h"
#include "sim/scene_snapshot.h"
#include "sim/simulation.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <utility>

namespace skyprune::sim {

namespace {

using Phase = JobMission::Phase;

/// The telemetry columns of the job's own, before the blades'.
constexpr std::size_t kJobColumns = 2;

/// The electrical power of a saw's motor beyond blade 0's (which electricalPower counts): its drive
/// torque times speed plus the winding's I^2 R, through the ESC's efficiency (sim/energy.h).
double extraSawPower_W(const cutting::CutStatus& b, double resistance_ohm, double efficiency) {
  const double mech_W = std::max(0.0, b.motor_torque_Nm * b.blade_speed_radps);
  return (mech_W + b.motor_current_A * b.motor_current_A * resistance_ohm) / efficiency;
}

/// Each rotor's reaction-torque coefficient, rotor 1 first (the power model's).
RotorVector rotorKm(const RotorsConfig& rotors) {
  const std::vector<RotorSpec> all = rotors.rotors();
  RotorVector k_m(static_cast<Eigen::Index>(all.size()));
  for (std::size_t i = 0; i < all.size(); ++i) k_m(static_cast<Eigen::Index>(i)) = all[i].k_m;
  return k_m;
}
using Meter = EnergyMeter<JobMission::kPhaseCount>;

class PruningJob final : public PruningJobMission {
 public:
  explicit PruningJob(const Scenario& s, JobPlan plan = {}) : s_(s), plan_(std::move(plan)) {}
  /// A job that owns its scenario (one whose generated branches were appended to it).
  PruningJob(std::unique_ptr<Scenario> own, JobPlan plan) : own_(std::move(own)), s_(*own_), plan_(std::move(plan)) {}

  const JobScene& scene() const override { return *scene_; }
  const JobMission& sequencer() const override { return *sequencer_; }

  void buildScene(physics::World& world, const std::filesystem::path& mesh_dir) override {
    scene_.emplace(buildJobScene(world, s_, mesh_dir));
    sequencer_.emplace(s_, scene_->geometry, scene_->engines.front().front()->params().motor.noLoadSpeed_radps(), plan_);
    const std::size_t n = scene_->engines.size();
    blades_ = scene_->saws.size();
    peak_summed_force_N_.assign(n, 0.0);
    power_ = {rotorKm(s_.robot.rotors), s_.robot.power.motor_esc_efficiency, s_.robot.power.duct_W_per_N,
              s_.robot.power.avionics_W, s_.robot.saw().motor.resistance_ohm};
    target_energy_.resize(n);
    cutting_.resize(n);
    piece_min_m_.resize(n);
    piece_hit_s_.resize(n);
  }

  MissionRequest plan(const MissionTick& tick, control::FlightTargets& t) override {
    const cutting::CutStatus* cs = cutStatus();
    // The feed loop reads the saws as one, as in a single cut: their mean speed, summed current.
    double blade_speed_radps = scene_->saws.front()->speed_radps(), current_A = cs != nullptr ? cs->motor_current_A : 0.0;
    if (blades_ > 1) {
      blade_speed_radps = 0.0;
      for (const auto& saw : scene_->saws) blade_speed_radps += saw->speed_radps() / static_cast<double>(blades_);
      current_A = 0.0;
      if (live_ >= 0) {
        for (const auto& engine : liveEngines()) current_A += engine->status().motor_current_A;
      }
    }
    const JobMission::Output plan =
        sequencer_->update({tick.t_s, tick.readings.p_W_m, tick.readings.v_W_mps, accelReading_W_mps2(tick),
                            blade_speed_radps, current_A,
                            tick.last.attitude_ref.angle_rad[1], readingPitch_rad(tick), tick.contact_sensed,
                            cs != nullptr && cs->separated(), cs != nullptr && cs->failure != cutting::CutFailure::None,
                            energy_.total_Wh()},
                           tick.dt_s);
    MissionRequest request;
    if (plan.target >= 0 && plan.target != live_) {
      // On to the next branch: the last one's saw is off already (backed off); the new one's engine
      // runs from here, and the contact sensor starts clear.
      if (live_ >= 0) {
        for (const auto& engine : liveEngines()) engine->setMotorEnabled(false);
      }
      live_ = plan.target;
      request.restart_contact_sensor = true;
    }
    t.p_ref_W_m = plan.p_ref_W_m;
    t.v_ref_W_mps = plan.v_ref_W_mps;
    request.path_moving = plan.hold_pitch_level || plan.phase == Phase::Transit || plan.phase == Phase::Return;
    t.hold_pitch_level = plan.hold_pitch_level;
    t.feed_pitch_rad = plan.feed_pitch_rad;
    t.duct_feed_N = plan.duct_feed_N;
    if (live_ >= 0) {
      for (const auto& engine : liveEngines()) {
        engine->setMotorEnabled(plan.saw_on);
        if (plan.missed) engine->markMissed(tick.t_s);
      }
      if (blades_ > 1) combine();
    }
    phase_ = plan.phase;
    // Moving on: the pieces of the targets done with, once still, become static where they lie.
    if (plan.target != target_) settlePieces(*scene_, plan.target);
    target_ = plan.target;
    // The feed is the point in a cut: no feed-forward cancels it. The heading is the job's.
    t.a_ref_W_mps2 = feedForward_W_mps2(tick.readings.q_WB, 0.0, s_.robot.mass_kg);
    t.yaw_rad = plan.yaw_rad;
    t.yaw_rate_radps = plan.yaw_rate_radps;
    t.yaw_accel_radps2 = 0.0;
    t.roll_pitch.reset();
    return request;
  }

  void afterControl(const SimulationState& st, const control::FlightCommands& cmd) override {
    if (phase_ == Phase::Cut && live_ >= 0) {
      cutting_[static_cast<std::size_t>(live_)].add(st.euler_true_rad, cmd.attitude_ref.angle_rad);
    }
  }

  const char* phaseName(const PhaseContext&) const override { return JobMission::name(phase_.value_or(Phase::Hover)); }
  std::optional<int> phaseIndex() const override {
    return phase_ ? std::optional<int>(static_cast<int>(*phase_)) : std::nullopt;
  }
  bool cutting() const override { return phase_ == Phase::Cut; }
  int target() const override { return target_; }
  double energy_Wh() const override { return energy_.total_Wh(); }
  /// The job's own columns, then with more than one blade each blade's (of the branch flown to;
  /// zero before the first).
  std::vector<TelemetryColumn> telemetryColumns() const override {
    std::vector<TelemetryColumn> columns = {{"target", 0}, {"energy_Wh", 6}};
    for (const TelemetryColumn& c : bladeColumns(blades_)) columns.push_back(c);
    return columns;
  }
  void fillSample(TelemetryRow& row) const override {
    row.mission[0] = static_cast<double>(target_);
    row.mission[1] = energy_.total_Wh();
    if (live_ >= 0) fillBladeColumns(scene_->engines[static_cast<std::size_t>(live_)], row, kJobColumns);
  }

  void beforeStep(double t_s, double dt_s) override {
    if (live_ < 0) return;
    for (const auto& engine : liveEngines()) engine->beforeStep(t_s, dt_s);
  }
  std::optional<bool> afterStep(double t_next_s) override {
    if (live_ < 0) return std::nullopt;
    if (blades_ == 1) {
      liveEngine().afterStep(t_next_s);
      return liveEngine().status().contact;
    }
    const auto& engines = liveEngines();
    for (const auto& engine : engines) engine->afterStep(t_next_s);
    shareSeparation(engines, t_next_s);
    combine();
    // The contact sensor: any blade's (the arm carries them together).
    return std::any_of(engines.begin(), engines.end(), [](const auto& e) { return e->status().contact; });
  }
  unsigned bladesInContact() const override { return live_ >= 0 ? contactMask(liveEngines()) : 0u; }

  void watch(const MissionWatch& w, SimulationState& st) override;

  std::optional<double> endTime_s() const override {
    // The job over and a second of hover after it: the run ends there.
    const std::optional<double> finished_s = sequencer_->finishedTime_s();
    return finished_s ? std::optional<double>(*finished_s + 1.0) : std::nullopt;
  }

  /// The branch flown to: its engine's status (one blade), or its blades' combined (several, as a
  /// single cut's: sim/cut_scene.h).
  const cutting::CutStatus* cutStatus() const override {
    if (live_ < 0) return nullptr;
    return blades_ == 1 ? &liveEngines().front()->status() : &live_cut_;
  }
  std::vector<const cutting::CutStatus*> bladeCutStatuses() const override {
    std::vector<const cutting::CutStatus*> out;
    if (blades_ > 1 && live_ >= 0) {
      for (const auto& engine : liveEngines()) out.push_back(&engine->status());
    }
    return out;
  }

  void addToSnapshot(render::Snapshot& snap) const override {
    // Its saws, every tree with its pieces as they fall, the cut point of the branch flown to
    // (the robot's own contact point between targets).
    for (std::size_t i = 0; i < scene_->saws.size(); ++i) addSaw(snap, s_.robot.saws[i], *scene_->saws[i]);
    for (const std::unique_ptr<physics::Tree>& tree : scene_->trees) addTree(snap, *tree);
    addPowerLine(snap, s_.power_line);
    for (const JobTarget& t : scene_->geometry.targets) {
      if (t.branch == target_) snap.cut_point_W_m = t.cut_point_W_m;
    }
  }

  void addPoses(std::vector<PoseBody>& out) const override {
    for (std::size_t i = 0; i < scene_->saws.size(); ++i) {
      addSawPoses(out, s_.robot.saws[i], *scene_->saws[i], static_cast<int>(i));
    }
    for (std::size_t i = 0; i < scene_->trees.size(); ++i) addTreePoses(out, *scene_->trees[i], static_cast<int>(i));
  }

  void report(RunResult& r) const override { r.job = jobReport(); }

 private:
  cutting::CutEngine& liveEngine() { return *liveEngines().front(); }
  const std::vector<std::unique_ptr<cutting::CutEngine>>& liveEngines() const {
    return scene_->engines[static_cast<std::size_t>(live_)];
  }
  /// Several blades: the live branch's cut combined, with the peak of the summed force.
  void combine() {
    live_cut_ = combinedCutStatus(liveEngines());
    double& peak_N = peak_summed_force_N_[static_cast<std::size_t>(live_)];
    peak_N = std::max(peak_N, live_cut_.main_force_N);
    live_cut_.peak_main_force_N = peak_N;
  }
  JobReport jobReport() const;

  std::unique_ptr<Scenario> own_;  ///< before s_, which refers to it when set
  const Scenario& s_;
  JobPlan plan_;
  std::optional<JobScene> scene_;
  std::optional<JobMission> sequencer_;
  std::optional<Phase> phase_;  ///< nullopt before the first control tick
  int target_ = -1;             ///< the branch flown to or cut (tree.branches index)
  int live_ = -1;               ///< the branch whose cutting engines run (the last one flown to)
  std::size_t blades_ = 1;      ///< the robot's saws
  cutting::CutStatus live_cut_;  ///< several blades: the live branch's cut combined, after the last step
  std::vector<double> peak_summed_force_N_;  ///< several blades: per branch, the largest summed cutting force
  PowerModel power_;
  Meter energy_;
  std::vector<Meter> target_energy_;
  std::vector<AttitudeAccumulator> cutting_;
  std::vector<std::optional<double>> piece_min_m_, piece_hit_s_;
  std::optional<double> min_line_m_, min_line_s_, tree_contact_s_;
  std::optional<double> piece_contact_s_;  ///< the airframe first touched a falling piece
  long tree_contact_samples_ = 0;
};

void PruningJob::watch(const MissionWatch& w, SimulationState& st) {
  const JobScene& js = *scene_;
  // Energy over the step: the rotors, ducts and saw as they ran through it.
  const cutting::CutStatus* cs = cutStatus();
  // (Several blades: blade 0's motor from its own status, the others' added.)
  const cutting::CutStatus* saw0 = cs != nullptr && blades_ > 1 ? &liveEngines().front()->status() : cs;
  const PowerDraw pd = electricalPower(power_, w.rotors.speeds_radps(), w.ducts.left_N(), w.ducts.right_N(),
                                       saw0 ? saw0->motor_torque_Nm : 0.0, saw0 ? saw0->blade_speed_radps : 0.0,
                                       saw0 ? saw0->motor_current_A : 0.0);
  double total_W = pd.total_W();
  if (cs != nullptr && blades_ > 1) {
    for (std::size_t i = 1; i < blades_; ++i) {
      total_W += extraSawPower_W(liveEngines()[i]->status(), s_.robot.saws[i].motor.resistance_ohm,
                                 s_.robot.power.motor_esc_efficiency);
    }
  }
  const auto phase = static_cast<std::size_t>(phase_.value_or(Phase::Hover));
  energy_.add(total_W, w.dt_s, phase);
  if (target_ >= 0) target_energy_[static_cast<std::size_t>(target_)].add(total_W, w.dt_s, phase);
  // The battery in use: what was drawn since it was put in.
  const double energy_Wh = energy_.total_Wh() - sequencer_->batteryStart_Wh();
  if (energy_Wh >= s_.robot.power.battery_capacity_Wh) {
    st.exit_status = ExitStatus::BatteryEmpty;
    char buf[96];
    std::snprintf(buf, sizeof buf, "battery empty: %.4g Wh drawn of %.4g Wh", energy_Wh,
                  s_.robot.power.battery_capacity_Wh);
    st.exit_reason = buf;
    return;
  }
  if (!w.control_tick) return;
  // Safety from the bodies' shapes, every control tick: the robot and each falling piece against
  // the line, the airframe against the tree.
  if (!js.line->empty()) {
    const double beyond_m = min_line_m_.value_or(std::numeric_limits<double>::infinity());
    double d_m = js.line->distance_m(w.world.airframeBody(), beyond_m);
    for (const auto& saw : js.saws) d_m = std::min(d_m, js.line->distance_m(saw->body(), beyond_m));
    if (d_m < beyond_m) {
      min_line_m_ = d_m;
      min_line_s_ = w.t_s;
    }
    for (std::size_t i = 0; i < js.trees.size(); ++i) {
      const btRigidBody* piece = js.trees[i]->freePiece();
      if (piece == nullptr) continue;
      const double piece_beyond_m = piece_min_m_[i].value_or(std::numeric_limits<double>::infinity());
      const double piece_m = js.line->distance_m(*piece, piece_beyond_m);
      if (piece_m < piece_beyond_m) piece_min_m_[i] = piece_m;
      if (piece_m < s_.power_line.clearance_m && !piece_hit_s_[i]) piece_hit_s_[i] = w.t_s;
    }
  }
  // A falling piece is no tree: a contact with one is logged on its own.
  auto is_piece = [&](const btCollisionObject* o) {
    return std::any_of(js.trees.begin(), js.trees.end(), [&](const auto& tree) { return o == tree->freePiece(); });
  };
  if (w.world.airframeTouches([&](const btCollisionObject* o) { return !is_piece(o); })) {
    ++tree_contact_samples_;
    if (!tree_contact_s_) tree_contact_s_ = w.t_s;
  }
  if (!piece_contact_s_ && w.world.airframeTouches(is_piece)) piece_contact_s_ = w.t_s;
}

JobReport PruningJob::jobReport() const {
  const JobScene& js = *scene_;
  JobReport r;
  r.finished_s = sequencer_->finishedTime_s();
  for (std::size_t p = 0; p < JobMission::kPhaseCount; ++p) {
    r.energy_by_phase_Wh.emplace_back(JobMission::name(static_cast<Phase>(p)), energy_.bucket_Wh(p));
  }
  r.energy_Wh = energy_.total_Wh();
  r.battery_capacity_Wh = s_.robot.power.battery_capacity_Wh;
  r.has_line = !js.line->empty();
  r.line_clearance_m = s_.power_line.clearance_m;
  r.min_line_distance_m = min_line_m_;
  r.min_line_distance_s = min_line_s_;
  r.tree_contact_s = tree_contact_s_;
  r.tree_contact_samples = tree_contact_samples_;
  r.piece_contact_s = piece_contact_s_;
  for (const Route& route : sequencer_->routes()) r.routes_W_m.push_back(route.points_W_m);
  std::vector<bool> listed(js.trees.size(), false);
  auto report = [&](const JobMission::Visit* v, std::size_t b) {
    TargetReport t;
    t.branch = static_cast<int>(b);
    t.diameter_m = s_.tree.branches[b].diameter_m;
    t.species = s_.tree.branches[b].species;
    listed[b] = true;
    if (v != nullptr) {
      t.sortie = v->sortie;
      t.no_route = v->no_route;
      t.battery_reserve = v->battery_reserve;
      t.estimate_Wh = v->estimate_Wh;
      t.transit_start_s = v->transit_start_s;
      t.arrive_s = v->arrive_s;
      t.end_s = v->end_s;
      t.route_length_m = v->route_length_m;
    }
    if (t.arrive_s) {
      const auto& engines = js.engines[b];
      if (engines.size() == 1) {
        t.cut = engines.front()->status();
      } else {
        cutting::CutStatus combined = combinedCutStatus(engines);
        combined.peak_main_force_N = peak_summed_force_N_[b];
        t.cut = combined;
        for (const auto& engine : engines) t.cut_blades.push_back(engine->status());
      }
      t.cutting_attitude = cutting_[b].stats();
    }
    for (std::size_t p = 0; p < JobMission::kPhaseCount; ++p) {
      const double e = target_energy_[b].bucket_Wh(p);
      if (e > 0.0) t.energy_by_phase_Wh.emplace_back(JobMission::name(static_cast<Phase>(p)), e);
    }
    t.energy_Wh = target_energy_[b].total_Wh();
    for (const physics::BranchPiece& piece : js.trees[b]->pieces()) {
      if (piece.name == "free") t.piece_final_W_m = piece.p_W_m;
    }
    t.piece_min_line_distance_m = piece_min_m_[b];
    t.piece_hit_line_s = piece_hit_s_[b];
    r.targets.push_back(std::move(t));
  };
  for (const JobMission::Visit& v : sequencer_->visits()) report(&v, static_cast<std::size_t>(v.branch));
  for (int b : sequencer_->plannedTargets()) {
    if (!listed[static_cast<std::size_t>(b)]) report(nullptr, static_cast<std::size_t>(b));  // never reached: the run ended first
  }
  return r;
}

}  // namespace

std::unique_ptr<Mission> makePruningJobMission(const Scenario& s) {
  if (s.tree.generator.branches == 0) return std::make_unique<PruningJob>(s);
  return std::make_unique<PruningJob>(std::make_unique<Scenario>(withGeneratedBranches(s)), JobPlan{});
}

std::unique_ptr<PruningJobMission> makePruningJob(const Scenario& s, JobPlan plan) {
  return std::make_unique<PruningJob>(s, std::move(plan));
}

}  // namespace skyprune::sim
