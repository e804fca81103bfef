// mission.type: clear_corridor. A pruning job (sim/missions/pruning_job.h) on a tree of listed and
// generated branches, whose targets are the corridor's plan (sim/corridor_plan.h): every branch
// intruding into corridor.clearance_m of the line's spans, cut outside it by corridor.cut_margin_m,
// from the outside in, in sorties of one battery each. Its report (summary.corridor) measures what
// is left inside the clearance on the bodies as the run left them: stumps and uncut branches.
#include "sim/missions/clear_corridor.h"

#include "assets/mesh.h"
#include "cutting/branch_section.h"
#include "cutting/specific_energy.h"
#include "sim/cut_scene.h"
#include "sim/job_route.h"
#include "sim/job_scene.h"
#include "sim/missions/clear_corridor_params.h"
#include "sim/missions/pruning_job.h"
#include "sim/simulation.h"
#include "sim/summary.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace skyprune::sim {

namespace {

/// What the saw can take at the approach speed (sim/corridor_plan.h, SawCapacity).
SawCapacity sawCapacity(const Scenario& local) {
  const cutting::CutEngineParams p = cutEngineParams(local);
  SawCapacity c;
  c.depth_m = p.saw.depthCapacity_m();
  const double i_A = p.motor.current_limit_A;
  const double power_W = i_A * (p.motor.supply_V - p.motor.resistance_ohm * i_A);  // shaft power at the limit
  const double u_mps = local.mission.approach_speed_mps;
  const double h_m = cutting::chipThickness_m(u_mps, p.saw.teeth, p.motor.noLoadSpeed_radps());
  const double k_Jpm3 = cutting::specificEnergy_Jpm3(p.energy, h_m);
  c.power_diameter_m = k_Jpm3 > 0.0 && u_mps > 0.0 ? power_W / (k_Jpm3 * p.saw.kerf_m * u_mps)
                                                   : std::numeric_limits<double>::infinity();
  return c;
}

BranchAxis axisOf(const JobTarget& t, const TreeBranchConfig& b) {
  return {t.base_W_m, t.tip_W_m, b.diameter_m, t.geometry_T.tip_diameter_m};
}

nlohmann::ordered_json vec(const Eigen::Vector3d& v) {
  return {tidyNumber(v.x()), tidyNumber(v.y()), tidyNumber(v.z())};
}

/// A branch's part as it stands at the end of the run: a body's mesh (branch frame, axis +z) at its
/// pose, as an axis from its lowest to its highest section with the radii there.
BranchAxis pieceAxis(const physics::BranchPiece& piece) {
  const std::vector<assets::MeshPart> parts = assets::loadMeshFile(piece.mesh_path);
  double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
  for (const assets::MeshPart& m : parts) {
    for (const Eigen::Vector3d& v : m.vertices_m) {
      z_lo = std::min(z_lo, v.z());
      z_hi = std::max(z_hi, v.z());
    }
  }
  double r_lo = 0.0, r_hi = 0.0;
  const double band_m = std::max(1e-3, 0.02 * (z_hi - z_lo));
  for (const assets::MeshPart& m : parts) {
    for (const Eigen::Vector3d& v : m.vertices_m) {
      if (v.z() < z_lo + band_m) r_lo = std::max(r_lo, v.head<2>().norm());
      if (v.z() > z_hi - band_m) r_hi = std::max(r_hi, v.head<2>().norm());
    }
  }
  return {piece.mesh_pose_W * Eigen::Vector3d(0.0, 0.0, z_lo), piece.mesh_pose_W * Eigen::Vector3d(0.0, 0.0, z_hi),
          2.0 * r_lo, 2.0 * r_hi};
}

/// What is left of one branch inside the clearance.
struct Residual {
  std::vector<BranchAxis> pieces;  ///< what stands of the branch at the end
  bool intrudes = false;
  double inside_m = 0.0;
  Eigen::Vector3d deepest_W_m = Eigen::Vector3d::Zero();
  double min_gap_m = std::numeric_limits<double>::infinity();
};

Residual residual(const physics::Tree& tree, const std::vector<Eigen::Vector3d>& line, double clearance_m) {
  Residual r;
  for (const physics::BranchPiece& piece : tree.pieces()) {
    if (!piece.attached || piece.mesh_path.empty()) continue;
    const BranchAxis a = pieceAxis(piece);
    r.pieces.push_back(a);
    const Intrusion in = intrusion(a, line, clearance_m);
    if (in.min_gap_m < r.min_gap_m) {
      r.min_gap_m = in.min_gap_m;
      r.deepest_W_m = a.at_W_m(in.deepest_m);
    }
    if (in.intrudes) {
      r.intrudes = true;
      r.inside_m += in.inside_m;  // the pieces of one branch follow one another along it
    }
  }
  return r;
}

class ClearCorridor final : public Mission {
 public:
  explicit ClearCorridor(const Scenario& s) : s_(s), job_s_(corridorJobScenario(s)) {
    plan_ = planCorridor(job_s_);
    const CorridorMissionParams& p = job_s_.mission.own.get<CorridorMissionParams>();
    job_ = makePruningJob(job_s_, JobPlan{plan_.order, p.battery_swaps, p.swap_time_s, true});
  }

  void buildScene(physics::World& world, const std::filesystem::path& mesh_dir) override {
    job_->buildScene(world, mesh_dir);
  }
  MissionRequest plan(const MissionTick& tick, control::FlightTargets& t) override { return job_->plan(tick, t); }
  void afterControl(const SimulationState& st, const control::FlightCommands& cmd) override {
    job_->afterControl(st, cmd);
  }
  const char* phaseName(const PhaseContext& ctx) const override { return job_->phaseName(ctx); }
  std::optional<int> phaseIndex() const override { return job_->phaseIndex(); }
  bool cutting() const override { return job_->cutting(); }
  int target() const override { return job_->target(); }
  double energy_Wh() const override { return job_->energy_Wh(); }
  std::vector<TelemetryColumn> telemetryColumns() const override {
    std::vector<TelemetryColumn> c = job_->telemetryColumns();
    c.push_back({"sortie", 0});
    return c;
  }
  void fillSample(TelemetryRow& row) const override {
    job_->fillSample(row);
    row.mission[job_->telemetryColumns().size()] = static_cast<double>(job_->sequencer().batteriesUsed());
  }
  void beforeStep(double t_s, double dt_s) override { job_->beforeStep(t_s, dt_s); }
  std::optional<bool> afterStep(double t_next_s) override { return job_->afterStep(t_next_s); }
  void watch(const MissionWatch& w, SimulationState& st) override { job_->watch(w, st); }
  std::optional<double> endTime_s() const override { return job_->endTime_s(); }
  const cutting::CutStatus* cutStatus() const override { return job_->cutStatus(); }
  void addToSnapshot(render::Snapshot& snap) const override { job_->addToSnapshot(snap); }
  void addPoses(std::vector<PoseBody>& out) const override { job_->addPoses(out); }
  void report(RunResult& r) const override { job_->report(r); }
  void addSummary(nlohmann::ordered_json& summary, const RunResult& r) const override;
  /// One planned target's entry in summary.corridor.targets; clears pieces_clear when its piece
  /// entered the line's clearance.
  nlohmann::ordered_json targetSummary(const CorridorTarget& t, const RunResult& r, bool& pieces_clear) const;

 private:
  const Scenario& s_;
  Scenario job_s_;  ///< before job_, which keeps a reference to it
  CorridorPlan plan_;
  std::unique_ptr<PruningJobMission> job_;
};

nlohmann::ordered_json ClearCorridor::targetSummary(const CorridorTarget& t, const RunResult& r, bool& pieces_clear) const {
  nlohmann::ordered_json o;
  o["branch"] = t.branch;
  o["diameter_m"] = job_s_.tree.branches[static_cast<std::size_t>(t.branch)].diameter_m;
  o["cut_point_m"] = vec(t.cut_point_W_m);
  o["cut_along_m"] = tidyNumber(t.cut.along_m);
  o["diameter_at_cut_m"] = tidyNumber(t.cut.diameter_m);
  o["fall_path_line_gap_m"] = tidyNumber(t.fall.line_gap_m);
  o["approach_offset_deg"] = t.cut_side.empty() ? nlohmann::ordered_json(nullptr)
                                                : nlohmann::ordered_json(tidyNumber(t.approach_offset_rad * 180.0 / M_PI));
  o["cut_side"] = t.cut_side.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(t.cut_side);
  if (t.shorter_first) {
    const TwoCuts& two = *t.shorter_first;
    const BranchAxis& axis = plan_.axes[static_cast<std::size_t>(t.branch)];
    o["shorter_first"] = {{"possible", two.ok},
                          {"outer_cut_along_m", tidyNumber(two.outer_along_m)},
                          {"outer_cut_point_m", vec(axis.at_W_m(two.outer_along_m))},
                          {"outer_fall_path_line_gap_m", tidyNumber(two.outer_fall.line_gap_m)},
                          {"inner_fall_path_line_gap_m", tidyNumber(two.inner_fall.line_gap_m)}};
  } else {
    o["shorter_first"] = nullptr;
  }
  const TargetReport* flown = nullptr;
  if (r.job) {
    for (const TargetReport& tr : r.job->targets) {
      if (tr.branch == t.branch) flown = &tr;
    }
  }
  if (!t.reason.empty() || flown == nullptr) {
    o["result"] = "not_attempted";
    o["reason"] = t.reason.empty() ? nlohmann::ordered_json("run_ended") : nlohmann::ordered_json(t.reason);
    o["sortie"] = nullptr;
    o["piece_final_position_m"] = nullptr;
  } else {
    const auto [result, failure] = jobTargetOutcome(*flown, r);
    o["result"] = result;
    o["reason"] = failure;
    o["sortie"] = flown->transit_start_s ? nlohmann::ordered_json(flown->sortie) : nullptr;
    o["piece_final_position_m"] = flown->piece_final_W_m ? vec(*flown->piece_final_W_m) : nullptr;
    if (flown->piece_hit_line_s) pieces_clear = false;
  }
  return o;
}

void ClearCorridor::addSummary(nlohmann::ordered_json& summary, const RunResult& r) const {
  const std::vector<Eigen::Vector3d>& line = job_s_.power_line.points_m;
  const double clearance_m = job_s_.corridor.clearance_m;
  const JobScene& scene = job_->scene();
  nlohmann::ordered_json c;
  c["clearance_m"] = clearance_m;
  c["cut_margin_m"] = job_s_.corridor.cut_margin_m;
  c["branches"] = job_s_.tree.branches.size();
  c["generated_branches"] = job_s_.tree.branches.size() - s_.tree.branches.size();
  nlohmann::ordered_json before = nlohmann::ordered_json::array(), after = nlohmann::ordered_json::array();
  for (const CorridorTarget& t : plan_.intruding) before.push_back(t.branch);
  // After: the bodies as the run left them, every branch (not only those planned).
  double worst_m = 0.0;
  std::optional<int> worst_branch;
  Eigen::Vector3d worst_at = Eigen::Vector3d::Zero();
  nlohmann::ordered_json tree = nlohmann::ordered_json::array();
  for (std::size_t b = 0; b < scene.trees.size(); ++b) {
    const Residual res = residual(*scene.trees[b], line, clearance_m);
    const BranchAxis& planned = plan_.axes[b];
    nlohmann::ordered_json standing = nlohmann::ordered_json::array();
    for (const BranchAxis& a : res.pieces) standing.push_back({vec(a.base_W_m), vec(a.tip_W_m)});
    tree.push_back({{"branch", b}, {"base_m", vec(planned.base_W_m)}, {"tip_m", vec(planned.tip_W_m)},
                    {"diameter_m", tidyNumber(planned.base_diameter_m)}, {"standing_m", standing}});
    if (!res.intrudes) continue;
    after.push_back(b);
    if (!worst_branch || res.inside_m > worst_m) {
      worst_m = res.inside_m;
      worst_branch = static_cast<int>(b);
      worst_at = res.deepest_W_m;
    }
  }
  c["intruding_before"] = before.size();
  c["intruding_after"] = after.size();
  c["cleared_fraction"] = before.empty() ? 1.0
                                          : tidyNumber(1.0 - static_cast<double>(after.size()) / static_cast<double>(before.size()));
  c["intruding_before_branches"] = before;
  c["intruding_after_branches"] = after;
  c["residual_encroachment_m"] = tidyNumber(worst_m);
  c["residual_encroachment_branch"] = worst_branch ? nlohmann::ordered_json(*worst_branch) : nullptr;
  c["residual_encroachment_at_m"] = worst_branch ? vec(worst_at) : nullptr;
  nlohmann::ordered_json targets = nlohmann::ordered_json::array();
  bool pieces_clear = true;
  for (const CorridorTarget& t : plan_.intruding) targets.push_back(targetSummary(t, r, pieces_clear));
  c["targets"] = targets;
  const JobMission& seq = job_->sequencer();
  c["sorties"] = seq.batteriesUsed();
  c["batteries_used"] = seq.batteriesUsed();
  c["time_s"] = r.job && r.job->finished_s ? nlohmann::ordered_json(tidyNumber(*r.job->finished_s)) : nullptr;
  c["energy_Wh"] = tidyNumber(job_->energy_Wh());
  c["pieces_clear_of_line"] = pieces_clear;
  nlohmann::ordered_json routes = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < seq.routes().size(); ++i) {
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const Eigen::Vector3d& p : seq.routes()[i].points_W_m) pts.push_back(vec(p));
    routes.push_back({{"sortie", seq.routeSorties()[i]}, {"points_m", pts}});
  }
  c["routes"] = routes;
  c["tree"] = tree;  // every branch: planned axis, and the parts standing at the end (base to top)
  summary["corridor"] = c;
  if (s_.checks.corridor_clear) {
    const bool clear = after.empty();
    const bool ended_well = r.exit_status == ExitStatus::Completed || s_.checks.exit_status == r.exit_status;
    const bool passed = ended_well && clear == *s_.checks.corridor_clear;
    summary["checks"].push_back(
        {{"name", "corridor_clear"}, {"passed", passed}, {"value", clear}, {"limit", *s_.checks.corridor_clear}});
    summary["passed"] = summary["passed"].get<bool>() && passed;
  }
}

/// Whether a single cut lower down than t's (kCutStep_m apart, no nearer the parent than stub_m,
/// within the saw) leaves a piece that falls clear of the line's clearance: chooseApproach then
/// takes it.
bool lowerCutFallsClear(const Scenario& job_s, const CorridorTarget& t, const BranchAxis& axis, const SawCapacity& saw);

/// An approach to a target: the cut's place, the heading and the side of the branch the blade enters.
struct Approach {
  double cut_along_m = 0.0;
  double offset_rad = 0.0;
  std::string cut_side;
};

/// The heading turns tried, smallest first: 0, +15, -15, ... +180 degrees.
constexpr double kHeadingStep_rad = M_PI / 12.0;
/// Lower cuts tried below the planned one, this far apart along the branch (down to stub_m from the parent).
constexpr double kCutStep_m = 0.2;
/// Within this of vertical a branch is upright: its weight bends it too little to choose a side by.
constexpr double kUprightLean_rad = M_PI / 180.0;

/// The side of the branch the blade enters flying t's heading: the weight bends a leaning branch
/// further over, its upper face (away from the lean) in tension, its lower one in compression.
std::string cutSide(const JobTarget& t) {
  const Eigen::Vector3d axis = (t.tip_W_m - t.base_W_m).normalized();
  const Eigen::Vector2d lean_xy = axis.head<2>();
  if (lean_xy.norm() < std::sin(kUprightLean_rad)) return "upright";
  // Feeding along the lean, the blade comes in from the upper face.
  const double along = t.R_WT.col(0).head<2>().normalized().dot(lean_xy.normalized());
  const double across = std::sin(kHeadingStep_rad);
  return along > across ? "tension" : along < -across ? "compression" : "across";
}

/// The highest cut (from the planned one down, kCutStep_m apart, no nearer the parent than stub_m)
/// and at it the smallest heading turn whose approach keeps the hull clear of `standing` and whose
/// piece falls clear of the line's clearance, entering the branch from its tension side (or
/// upright); failing that at every cut, the same entering across the bending, then from the
/// compression side (the kerf closes on the blade: a pinch risk); nullopt when no cut and heading
/// are clear.
std::optional<Approach> chooseApproach(Scenario& job_s, const CorridorTarget& target, const BranchAxis& axis,
                                       const RouteWorld& standing, const RobotHull& hull, const CutRules& rules) {
  const int b = target.branch;
  TreeBranchConfig& branch = job_s.tree.branches[static_cast<std::size_t>(b)];
  const TreeBranchConfig before = branch;
  const std::vector<Eigen::Vector3d>& line = job_s.power_line.points_m;
  std::optional<Approach> found, across, compression;
  for (double along = target.cut.along_m; along >= rules.stub_m - 1e-9 && !found; along -= kCutStep_m) {
    const double d = axis.diameterAt_m(along);
    if (d > rules.saw.depth_m || d > rules.saw.power_diameter_m) break;  // thicker further down
    if (fallPath(axis, along, line, job_s.tree.trunk_base_m.z()).line_gap_m < job_s.power_line.clearance_m) continue;
    branch.cut_height_m = along;
    for (int k = 0; k <= 12 && !found; ++k) {
      for (int sign : {+1, -1}) {
        if ((k == 0 || k == 12) && sign < 0) continue;
        branch.approach_offset_rad = sign * k * kHeadingStep_rad;
        JobTarget t = jobTarget(job_s, static_cast<std::size_t>(b));
        t.entry_W_m = entryPoint(standing, t);
        if (!hullPathClear(standing, hull, approachPath(t), t.yaw_rad, b, kHullMargin_m)) continue;
        Approach a{along, *branch.approach_offset_rad, cutSide(t)};
        if (a.cut_side == "tension" || a.cut_side == "upright") {
          found = a;
          break;
        }
        std::optional<Approach>& other = a.cut_side == "across" ? across : compression;
        if (!other) other = a;
      }
    }
  }
  branch = before;
  if (found) return found;
  return across ? across : compression;
}

bool lowerCutFallsClear(const Scenario& job_s, const CorridorTarget& t, const BranchAxis& axis, const SawCapacity& saw) {
  for (double along = t.cut.along_m - kCutStep_m; along >= job_s.corridor.stub_m - 1e-9; along -= kCutStep_m) {
    const double d = axis.diameterAt_m(along);
    if (d > saw.depth_m || d > saw.power_diameter_m) return false;  // thicker further down
    if (fallPath(axis, along, job_s.power_line.points_m, job_s.tree.trunk_base_m.z()).line_gap_m >=
        job_s.power_line.clearance_m) {
      return true;
    }
  }
  return false;
}

}  // namespace

Scenario corridorJobScenario(const Scenario& s) {
  Scenario j = withGeneratedBranches(s);
  j.mission.order = TargetOrder::Given;  // the plan's order
  return j;
}

CorridorPlan planCorridor(Scenario& job_s) {
  CorridorPlan plan;
  const std::vector<Eigen::Vector3d>& line = job_s.power_line.points_m;
  const JobGeometry g = jobGeometry(job_s);
  for (std::size_t i = 0; i < g.targets.size(); ++i) {
    const TreeBranchConfig& b = job_s.tree.branches[i];
    const BranchAxis axis = axisOf(g.targets[i], b);
    plan.axes.push_back(axis);
    CorridorTarget t;
    t.branch = static_cast<int>(i);
    t.before = intrusion(axis, line, job_s.corridor.clearance_m);
    if (!t.before.intrudes) continue;
    const CutRules rules{job_s.corridor.clearance_m, job_s.corridor.cut_margin_m, job_s.corridor.stub_m,
                         sawCapacity(g.targets[i].local)};
    t.cut = chooseCut(axis, line, rules);
    t.cut_point_W_m = axis.at_W_m(t.cut.along_m);
    t.reason = t.cut.reason;
    if (t.cut.ok) job_s.tree.branches[i].cut_height_m = t.cut.along_m;
    plan.intruding.push_back(t);
  }
  // With the cuts set: can the robot reach each, and does its piece fall clear of the line?
  const JobGeometry cut_g = jobGeometry(job_s);
  std::vector<Eigen::Vector3d> points;
  std::vector<int> flown;
  for (CorridorTarget& t : plan.intruding) {
    if (!t.reason.empty()) continue;
    const JobTarget& jt = cut_g.targets[static_cast<std::size_t>(t.branch)];
    const BranchAxis axis = axisOf(jt, job_s.tree.branches[static_cast<std::size_t>(t.branch)]);
    t.cut_point_W_m = jt.cut_point_W_m;
    const double robot_gap_m = polylineDistance_m(jt.standoff_W_m, jt.standoff_W_m, line) - cut_g.robot_radius_m;
    t.fall = fallPath(axis, t.cut.along_m, line, job_s.tree.trunk_base_m.z());
    if (robot_gap_m < job_s.power_line.clearance_m) {
      t.reason = "robot_would_enter_line_clearance";
    } else if (t.fall.line_gap_m < job_s.power_line.clearance_m) {
      // Cut it shorter first: planned and reported; a branch's body takes one cut in the scene, so
      // the two are not flown (chooseApproach still tries lower single cuts first).
      t.shorter_first = planTwoCuts(axis, t.cut.along_m, line, job_s.tree.trunk_base_m.z(), job_s.power_line.clearance_m);
      t.reason = t.shorter_first->ok ? "needs_two_cuts" : "piece_would_fall_through_line_clearance";
      if (lowerCutFallsClear(job_s, t, axis, sawCapacity(jt.local))) {
        t.reason.clear();
        t.shorter_first.reset();
        points.push_back(t.cut_point_W_m);
        flown.push_back(t.branch);
      }
    } else {
      points.push_back(t.cut_point_W_m);
      flown.push_back(t.branch);
    }
  }
  std::vector<int> outside_in;
  for (int k : outsideInOrder(points, job_s.tree.trunk_base_m.head<2>())) outside_in.push_back(flown[static_cast<std::size_t>(k)]);
  // The approaches, from the outside in: each branch in turn the outermost whose approach is clear
  // of the tree as it will stand then (the branches cut before it stumps), its heading the
  // smallest turn from facing the trunk that keeps the robot's hull clear of every other branch.
  RouteWorld standing = cut_g.route_world;
  std::vector<int> pending = outside_in;
  auto target = [&](int b) -> CorridorTarget& {
    for (CorridorTarget& t : plan.intruding) {
      if (t.branch == b) return t;
    }
    throw std::logic_error("planCorridor: a flown branch that does not intrude");
  };
  while (!pending.empty()) {
    bool took = false;
    for (std::size_t k = 0; k < pending.size() && !took; ++k) {
      const int b = pending[k];
      CorridorTarget& t = target(b);
      const BranchAxis& axis = plan.axes[static_cast<std::size_t>(b)];
      const CutRules rules{job_s.corridor.clearance_m, job_s.corridor.cut_margin_m, job_s.corridor.stub_m,
                           sawCapacity(cut_g.targets[static_cast<std::size_t>(b)].local)};
      const std::optional<Approach> a = chooseApproach(job_s, t, axis, standing, cut_g.hull, rules);
      if (!a) continue;
      TreeBranchConfig& branch = job_s.tree.branches[static_cast<std::size_t>(b)];
      branch.approach_offset_rad = a->offset_rad;
      branch.cut_height_m = a->cut_along_m;
      t.approach_offset_rad = a->offset_rad;
      t.cut_side = a->cut_side;
      t.cut.along_m = a->cut_along_m;
      t.cut.diameter_m = axis.diameterAt_m(a->cut_along_m);
      t.cut_point_W_m = jobTarget(job_s, static_cast<std::size_t>(b)).cut_point_W_m;
      t.fall = fallPath(axis, a->cut_along_m, job_s.power_line.points_m, job_s.tree.trunk_base_m.z());
      for (Obstacle& o : standing.obstacles) {
        if (o.owner == b) {
          o.b_W_m = t.cut_point_W_m;  // its stump from now on (the branch is the first of its own)
          break;
        }
      }
      plan.order.push_back(b);
      pending.erase(pending.begin() + static_cast<std::ptrdiff_t>(k));
      took = true;
    }
    if (took) continue;
    for (int b : pending) target(b).reason = "no_clear_approach";
    break;
  }
  return plan;
}

std::unique_ptr<Mission> makeClearCorridorMission(const Scenario& s) { return std::make_unique<ClearCorridor>(s); }

}  // namespace skyprune::sim
