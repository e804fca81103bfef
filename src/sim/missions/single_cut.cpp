// mission.type: cut. One branch on one tree, cut from a stand-off hover (sim/cut_mission.h is its
// sequencer, sim/cut_scene.h its scene): the robot starts at the stand-off, and the cut engine of
// the branch runs every physics tick.
#include "sim/poses.h"
#include "sim/missions/single_cut.h"

#include "sim/cut_mission.h"
#include "sim/cut_scene.h"
#include "sim/observers.h"
#include "sim/scene_snapshot.h"
#include "sim/simulation.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>

namespace skyprune::sim {

namespace {

/// The feed loop's telemetry columns, before the blades'.
constexpr std::size_t kFeedColumns = 5;

class SingleCut final : public Mission {
 public:
  explicit SingleCut(const Scenario& s) : s_(s) {}

  std::optional<Eigen::Vector3d> startPosition_W_m() const override { return cutGeometry(s_).standoff_p_W_m; }

  void buildScene(physics::World& world, const std::filesystem::path& mesh_dir) override {
    scene_.emplace(buildCutScene(world, s_, mesh_dir));
    sequencer_.emplace(s_, scene_->geometry, scene_->engines.front()->params().motor.noLoadSpeed_radps());
    cut_ = combinedCutStatus(scene_->engines);
  }

  MissionRequest plan(const MissionTick& tick, control::FlightTargets& t) override {
    const cutting::CutStatus& cs = cut_;
    // The feed loop reads the saws as one (cut_mission.cpp, feedConfig): their summed current, mean speed.
    double current_A = 0.0, blade_speed_radps = 0.0;
    for (const auto& engine : scene_->engines) {
      current_A += engine->status().motor_current_A;
      blade_speed_radps += engine->status().blade_speed_radps / static_cast<double>(scene_->engines.size());
    }
    const CutMission::Output plan =
        sequencer_->update({tick.t_s, tick.readings.p_W_m, tick.readings.v_W_mps, accelReading_W_mps2(tick),
                            blade_speed_radps, current_A, tick.last.attitude_ref.angle_rad[1],
                            readingPitch_rad(tick), tick.contact_sensed, cs.separated(),
                            cs.failure != cutting::CutFailure::None},
                           tick.dt_s);
    t.p_ref_W_m = plan.p_ref_W_m;
    t.v_ref_W_mps = plan.v_ref_W_mps;
    t.hold_pitch_level = plan.hold_pitch_level;
    t.feed_pitch_rad = plan.feed_pitch_rad;
    t.duct_feed_N = plan.duct_feed_N;
    for (const auto& engine : scene_->engines) {
      engine->setMotorEnabled(plan.saw_on);
      if (plan.missed) engine->markMissed(tick.t_s);
    }
    if (plan.missed) cut_ = combinedCutStatus(scene_->engines);
    phase_ = plan.phase;
    feed_out_ = plan.feed;
    // In a cut the feed is the point (it pushes the blade through the wood): no feed-forward
    // cancels it.
    t.a_ref_W_mps2 = feedForward_W_mps2(tick.readings.q_WB, 0.0, s_.robot.mass_kg);
    referenceYaw(s_, tick.t_s, t);
    t.roll_pitch.reset();
    return {plan.hold_pitch_level, false};
  }

  void afterControl(const SimulationState& st, const control::FlightCommands&) override {
    // The speeds flown, from the truth: the cut feeds along +x_W (its frame is the world's).
    feed_.add(st.t_s, st.truth.p_WB_m.x(), &cut_);
  }

  const char* phaseName(const PhaseContext&) const override { return CutMission::name(phase_); }
  std::optional<int> phaseIndex() const override { return static_cast<int>(phase_); }
  bool cutting() const override { return phase_ == CutMission::Phase::Cut; }

  void beforeStep(double t_s, double dt_s) override {
    for (const auto& engine : scene_->engines) engine->beforeStep(t_s, dt_s);
  }
  std::optional<bool> afterStep(double t_next_s) override {
    // The kerf as drawn before this step, for what a snap leaves (blade 0's; the video only).
    const bool was_separated = cut_.separated();
    if (!was_separated) {
      if (auto m = kerfMark(scene_->engines[0]->status(), *scene_->tree, *scene_->saws[0], s_.robot.saws[0].blade.kerf_m)) {
        last_kerf_ = m;
      }
    }
    for (const auto& engine : scene_->engines) engine->afterStep(t_next_s);
    shareSeparation(scene_->engines, t_next_s);
    cut_ = combinedCutStatus(scene_->engines);
    if (!was_separated && cut_.separation == cutting::Separation::Snapped && last_kerf_) {
      for (const physics::BranchPiece& piece : scene_->tree->pieces()) {
        if (piece.name == "free") last_kerf_->T_W_piece = piece.mesh_pose_W;
      }
      snap_mark_ = last_kerf_;
    }
    if (scene_->engines.size() > 1) {  // the peak of the summed force, as telemetry's cutting_force_N sums it
      peak_summed_force_N_ = std::max(peak_summed_force_N_, cut_.main_force_N);
      cut_.peak_main_force_N = peak_summed_force_N_;
    }
    // The contact sensor: any blade's contact (the arm carries them together).
    return std::any_of(scene_->engines.begin(), scene_->engines.end(), [](const auto& e) { return e->status().contact; });
  }
  unsigned bladesInContact() const override { return contactMask(scene_->engines); }

  void watch(const MissionWatch& w, SimulationState&) override {
    // The falling piece against the robot, at the control rate, until it first strikes it: at the
    // separation the blade is still in the kerf, touching both faces, so a strike counts only once
    // the piece has been clear of the robot.
    if (strike_s_ || !w.control_tick) return;
    const btRigidBody* piece = scene_->tree->freePiece();
    if (piece == nullptr) return;
    const char* part = nullptr;
    if (std::any_of(scene_->saws.begin(), scene_->saws.end(), [piece](const auto& saw) { return saw->touches(*piece); })) {
      part = "blade";
    } else if (w.world.airframeTouches([piece](const btCollisionObject* o) { return o == piece; })) {
      part = "airframe";
    }
    if (part == nullptr) {
      piece_clear_ = true;
    } else if (piece_clear_) {
      strike_s_ = w.t_s;
      strike_part_ = part;
    }
  }

  const cutting::CutStatus* cutStatus() const override { return &cut_; }
  std::vector<const cutting::CutStatus*> bladeCutStatuses() const override {
    std::vector<const cutting::CutStatus*> out;
    if (scene_->engines.size() > 1) {
      for (const auto& engine : scene_->engines) out.push_back(&engine->status());
    }
    return out;
  }

  /// The feed loop as it saw and decided (docs/reference.md, the telemetry columns), then with more
  /// than one blade each blade's own columns.
  std::vector<TelemetryColumn> telemetryColumns() const override {
    std::vector<TelemetryColumn> columns = {{"feed_v_ref_mps", 6}, {"feed_v_est_mps", 6}, {"feed_resistance_N", 4},
                                            {"feed_forward_N", 4}, {"feed_duct_N", 4}};
    for (const TelemetryColumn& c : bladeColumns(scene_->engines.size())) columns.push_back(c);
    return columns;
  }
  void fillSample(TelemetryRow& row) const override {
    row.mission[0] = feed_out_.v_ref_mps;
    row.mission[1] = feed_out_.v_est_mps;
    row.mission[2] = feed_out_.resistance_N;
    row.mission[3] = feed_out_.feed_forward_N;
    row.mission[4] = feed_out_.duct_N;
    fillBladeColumns(scene_->engines, row, kFeedColumns);
  }

  void addToSnapshot(render::Snapshot& snap) const override {
    for (std::size_t i = 0; i < scene_->saws.size(); ++i) addSaw(snap, s_.robot.saws[i], *scene_->saws[i]);
    addTree(snap, *scene_->tree);
    snap.cut_point_W_m = scene_->geometry.cut_point_W_m;
    for (std::size_t i = 0; i < scene_->saws.size(); ++i) {
      addKerf(snap, scene_->engines[i]->status(), *scene_->tree, *scene_->saws[i], s_.robot.saws[i].blade.kerf_m);
    }
    if (snap_mark_) addSnapMarks(snap, *snap_mark_, *scene_->tree);
  }

  void addPoses(std::vector<PoseBody>& out) const override {
    for (std::size_t i = 0; i < scene_->saws.size(); ++i) {
      addSawPoses(out, s_.robot.saws[i], *scene_->saws[i], static_cast<int>(i));
    }
    addTreePoses(out, *scene_->tree, 0);
  }

  void report(RunResult& r) const override {
    r.cut = cut_;
    r.approach_speed_mps = feed_.approachSpeed_mps();
    if (const auto f = feed_.feedSpeed()) {
      r.feed_speed_mps = f->mean_mps;
      r.feed_speed_sd_mps = f->sd_mps;
    }
    if (scene_->engines.size() > 1) {
      for (const auto& engine : scene_->engines) r.cut_blades.push_back(engine->status());
    }
    r.piece_strike_s = strike_s_;
    r.piece_strike_part = strike_part_;
    for (const physics::BranchPiece& piece : scene_->tree->pieces()) {
      if (piece.name == "free") r.free_piece_final_W_m = piece.p_W_m;
    }
  }

 private:
  const Scenario& s_;
  std::optional<CutScene> scene_;
  std::optional<CutMission> sequencer_;
  cutting::CutStatus cut_;  ///< the blades' cut combined (combinedCutStatus), after the last step
  std::optional<KerfMark> last_kerf_;  ///< blade 0's kerf as last drawn before the separation (video)
  std::optional<KerfMark> snap_mark_;  ///< set when the branch snapped: what the video draws of it
  double peak_summed_force_N_ = 0.0;  ///< several blades: the largest summed cutting force so far
  CutMission::Phase phase_ = CutMission::Phase::Settle;
  control::FeedController::Output feed_out_;
  FeedMeter feed_;
  bool piece_clear_ = false;        ///< the falling piece has been clear of the robot since the separation
  std::optional<double> strike_s_;  ///< then first touched it again
  std::string strike_part_;
};

}  // namespace

std::unique_ptr<Mission> makeSingleCutMission(const Scenario& s) { return std::make_unique<SingleCut>(s); }

}  // namespace skyprune::sim
