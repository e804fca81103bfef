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

 private:
  const Scenario& s_;
  Scenario job_s_;  ///< before job_, which keeps a reference to it
  CorridorPlan plan_;
  std::unique_ptr<PruningJobMission> job_;
};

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
  for (const CorridorTarget& t : plan_.intruding) {
    nlohmann::ordered_json o;
    o["branch"] = t.branch;
    o["diameter_m"] = job_s_.tree.branches[static_cast<std::size_t>(t.branch)].diameter_m;
    o["cut_point_m"] = vec(t.cut_point_W_m);
    o["cut_along_m"] = tidyNumber(t.cut.along_m);
    o["diameter_at_cut_m"] = tidyNumber(t.cut.diameter_m);
    o["fall_path_line_gap_m"] = tidyNumber(t.fall.line_gap_m);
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
    targets.push_back(o);
  }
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

}  // namespace

Scenario corridorJobScenario(const Scenario& s) {
  Scenario j = s;
  const TreeGeneratorConfig& g = s.tree.generator;
  if (g.branches > 0) j.tree.trunk_diameter_m = g.trunk_diameter_m;
  for (const GeneratedBranch& gb : generateBranches(g)) {
    TreeBranchConfig b;
    b.diameter_m = gb.diameter_m;
    b.species = g.species;
    b.species_where = g.species_where;
    b.height_m = gb.height_m;
    b.azimuth_deg = gb.azimuth_deg;
    b.lean_deg = gb.lean_deg;
    b.cut_height_m = 0.5 * cutting::allometricLength_m(gb.diameter_m);  // the plan sets the flown ones'
    j.tree.branches.push_back(b);
  }
  j.tree.generator.branches = 0;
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
      t.reason = "piece_would_fall_through_line_clearance";
    } else {
      points.push_back(t.cut_point_W_m);
      flown.push_back(t.branch);
    }
  }
  for (int k : outsideInOrder(points, job_s.tree.trunk_base_m.head<2>())) plan.order.push_back(flown[static_cast<std::size_t>(k)]);
  return plan;
}

std::unique_ptr<Mission> makeClearCorridorMission(const Scenario& s) { return std::make_unique<ClearCorridor>(s); }

}  // namespace skyprune::sim
