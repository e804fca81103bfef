#include "sim/summary.h"

#include "sim/simulation.h"

#include "common/version.h"

#include <cmath>
#include <limits>

namespace skyprune::sim {

namespace {

/// Rounds to 9 significant digits so the summary reads cleanly; equal runs still give equal bytes.
double tidy(double x) {
  if (!std::isfinite(x) || x == 0.0) return x;
  const double scale = std::pow(10.0, 8 - static_cast<int>(std::floor(std::log10(std::abs(x)))));
  return std::round(x * scale) / scale;
}

nlohmann::ordered_json attitudeJson(const AttitudeStats& a) {
  nlohmann::ordered_json j;
  j["max_abs_roll_deg"] = tidy(a.max_abs_roll_deg);
  j["max_abs_pitch_deg"] = tidy(a.max_abs_pitch_deg);
  j["max_abs_yaw_error_deg"] = tidy(a.max_abs_yaw_error_deg);
  j["rms_roll_error_deg"] = tidy(a.rms_roll_error_deg);
  j["rms_pitch_error_deg"] = tidy(a.rms_pitch_error_deg);
  j["rms_yaw_error_deg"] = tidy(a.rms_yaw_error_deg);
  return j;
}

void addLimitCheck(nlohmann::ordered_json& checks, const char* name, const std::optional<double>& limit, double value) {
  if (!limit) return;
  checks.push_back({{"name", name}, {"passed", value <= *limit}, {"value", tidy(value)}, {"limit", *limit}});
}

nlohmann::ordered_json optTidy(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(tidy(*v)) : nlohmann::ordered_json(nullptr);
}

/// What the cut achieved, as the summary and its checks judge it.
struct CutOutcome {
  bool attempted = false, success = false;
  std::optional<double> duration_s;  ///< first contact to separation
};

CutOutcome cutOutcome(const RunResult& r) {
  CutOutcome o;
  o.attempted = r.cut.has_value();
  // A run that crashed or diverged before or at the separation's tick did not finish the cut: the
  // separation the cut engine saw may be the body's failure, not the blade's work.
  const bool ended_badly = r.exit_status != ExitStatus::Completed;
  const bool separated_in_time =
      o.attempted && r.cut->separated() && r.cut->separation_s && *r.cut->separation_s < r.sim_time_s - 1e-9;
  o.success = o.attempted && r.cut->separated() && (!ended_badly || separated_in_time);
  if (o.success && r.cut->first_contact_s) o.duration_s = *r.cut->separation_s - *r.cut->first_contact_s;
  return o;
}

/// Each blade's cut, blade 0 first (summary.cut.blades[] and summary.job.targets[].blades[]).
nlohmann::ordered_json bladesJson(const Scenario& sc, const std::vector<cutting::CutStatus>& cut_blades) {
  auto opt = optTidy;
  nlohmann::ordered_json blades = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < cut_blades.size(); ++i) {
    const cutting::CutStatus& b = cut_blades[i];
    nlohmann::ordered_json j;
    j["blade"] = i;
    j["spin"] = nameOf(kRotorSpinNames, sc.robot.saws.at(i).spin);
    j["contact_time_s"] = opt(b.first_contact_s);
    j["separation_time_s"] = opt(b.separation_s);
    j["failure"] = b.failure != cutting::CutFailure::None ? nlohmann::ordered_json(cutting::toString(b.failure))
                                                           : nlohmann::ordered_json(nullptr);
    j["failure_time_s"] = opt(b.failure_s);
    j["peak_cutting_force_N"] = tidy(b.peak_main_force_N);
    j["min_blade_speed_radps"] = opt(b.min_blade_speed_radps);
    blades.push_back(j);
  }
  return blades;
}

/// The cut block: filled by a cut mission, present with nothing attempted otherwise.
nlohmann::ordered_json cutJson(const Scenario& sc, const RunResult& r, const CutOutcome& outcome) {
  nlohmann::ordered_json cut;
  const bool attempted = outcome.attempted, success = outcome.success;
  const std::optional<double>& duration = outcome.duration_s;
  auto opt = optTidy;
  cut["attempted"] = attempted;
  cut["success"] = success;
  cut["contact_time_s"] = attempted ? opt(r.cut->first_contact_s) : nullptr;
  cut["separation_time_s"] = attempted ? opt(r.cut->separation_s) : nullptr;
  cut["cut_duration_s"] = opt(duration);
  cut["separation"] = success ? nlohmann::ordered_json(nameOf(cutting::kSeparationNames, r.cut->separation))
                             : nlohmann::ordered_json(nullptr);
  cut["failure"] = attempted && r.cut->failure != cutting::CutFailure::None
                       ? nlohmann::ordered_json(cutting::toString(r.cut->failure))
                       : nlohmann::ordered_json(nullptr);
  cut["failure_time_s"] = attempted ? opt(r.cut->failure_s) : nullptr;
  cut["peak_cutting_force_N"] = attempted ? tidy(r.cut->peak_main_force_N) : 0.0;
  cut["min_blade_speed_radps"] = attempted ? opt(r.cut->min_blade_speed_radps) : nullptr;
  cut["diameter_m"] = sc.branch.diameter_m;
  cut["free_piece_final_position_m"] =
      r.free_piece_final_W_m ? nlohmann::ordered_json({tidy(r.free_piece_final_W_m->x()), tidy(r.free_piece_final_W_m->y()),
                                                       tidy(r.free_piece_final_W_m->z())})
                             : nlohmann::ordered_json(nullptr);
  // What was flown (the truth) beside what was asked.
  cut["asked_approach_speed_mps"] = sc.mission.approach_speed_mps;
  cut["approach_speed_mps"] = attempted ? opt(r.approach_speed_mps) : nullptr;
  cut["feed_mode"] = nameOf(control::kFeedModeNames, sc.mission.feed.mode);
  cut["feed_speed_mps"] = attempted ? opt(r.feed_speed_mps) : nullptr;
  cut["feed_speed_sd_mps"] = attempted ? opt(r.feed_speed_sd_mps) : nullptr;
  // The cut-off piece striking the robot on its way down (null: it fell clear).
  cut["piece_strike_time_s"] = attempted ? opt(r.piece_strike_s) : nullptr;
  cut["piece_strike_part"] = attempted && r.piece_strike_s ? nlohmann::ordered_json(r.piece_strike_part) : nullptr;
  // Several blades: each one's cut (one blade: the section above is its own).
  if (!r.cut_blades.empty()) cut["blades"] = bladesJson(sc, r.cut_blades);
  return cut;
}

nlohmann::ordered_json attitudeSection(const RunResult& r) {
  nlohmann::ordered_json att = attitudeJson(r.attitude);
  if (r.cutting_attitude && r.cutting_attitude->samples > 0) {
    att["cutting"] = attitudeJson(*r.cutting_attitude);
  } else {
    nlohmann::ordered_json cutting;
    for (const char* k : {"max_abs_roll_deg", "max_abs_pitch_deg", "max_abs_yaw_error_deg", "rms_roll_error_deg",
                          "rms_pitch_error_deg", "rms_yaw_error_deg"}) {
      cutting[k] = nullptr;  // no cutting phase in this run
    }
    att["cutting"] = cutting;
  }
  return att;
}

nlohmann::ordered_json vec3Json(const Eigen::Vector3d& v) { return {tidy(v.x()), tidy(v.y()), tidy(v.z())}; }

nlohmann::ordered_json energyJson(const std::vector<std::pair<std::string, double>>& by_phase) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [name, e] : by_phase) j[name] = tidy(e);
  return j;
}

/// What became of a target: cut, failed (the cut's failure, or the run ended during it), skipped
/// (no clear route) or not_attempted (the run ended first).
std::pair<std::string, nlohmann::ordered_json> targetOutcome(const TargetReport& t, const RunResult& r) {
  const std::string ended = r.exit_status == ExitStatus::BatteryEmpty ? "battery_empty" : "run_ended";
  if (t.no_route) return {"skipped", "no_route"};
  if (t.battery_reserve) return {"skipped", "battery_reserve"};
  if (!t.arrive_s) return {"not_attempted", t.transit_start_s ? nlohmann::ordered_json(ended) : nullptr};
  if (t.cut && t.cut->separated()) return {"cut", nullptr};
  if (t.cut && t.cut->failure != cutting::CutFailure::None) return {"failed", cutting::toString(t.cut->failure)};
  return {"failed", t.end_s ? nlohmann::ordered_json("not_separated") : nlohmann::ordered_json(ended)};
}

bool pieceHitLine(const JobReport& j) {
  for (const TargetReport& t : j.targets) {
    if (t.piece_hit_line_s) return true;
  }
  return false;
}

bool allTargetsCut(const JobReport& j, const RunResult& r) {
  for (const TargetReport& t : j.targets) {
    if (targetOutcome(t, r).first != "cut") return false;
  }
  return !j.targets.empty();
}

/// summary.job: each target as it went, and the job's totals.
nlohmann::ordered_json jobJson(const Scenario& sc, const RunResult& r, const JobReport& j) {
  auto opt = optTidy;
  nlohmann::ordered_json job;
  job["order"] = nameOf(kTargetOrderNames, sc.mission.order);
  nlohmann::ordered_json targets = nlohmann::ordered_json::array();
  int cut = 0;
  for (const TargetReport& t : j.targets) {
    const auto [result, failure] = targetOutcome(t, r);
    cut += result == "cut" ? 1 : 0;
    nlohmann::ordered_json o;
    o["branch"] = t.branch;
    o["diameter_m"] = t.diameter_m;
    o["species"] = t.species;
    o["result"] = result;
    o["failure"] = failure;
    o["transit_start_s"] = opt(t.transit_start_s);
    o["arrive_s"] = opt(t.arrive_s);
    o["contact_time_s"] = t.cut ? opt(t.cut->first_contact_s) : nullptr;
    o["separation_time_s"] = t.cut ? opt(t.cut->separation_s) : nullptr;
    o["end_s"] = opt(t.end_s);
    o["route_length_m"] = tidy(t.route_length_m);
    o["estimate_Wh"] = t.estimate_Wh > 0.0 ? nlohmann::ordered_json(tidy(t.estimate_Wh)) : nullptr;
    const bool separated = t.cut && t.cut->separated() && t.cut->first_contact_s;
    o["cut_duration_s"] = separated ? nlohmann::ordered_json(tidy(*t.cut->separation_s - *t.cut->first_contact_s)) : nullptr;
    o["separation"] = separated ? nlohmann::ordered_json(nameOf(cutting::kSeparationNames, t.cut->separation)) : nullptr;
    o["peak_cutting_force_N"] = t.cut ? tidy(t.cut->peak_main_force_N) : 0.0;
    if (t.cutting_attitude.samples > 0) {
      o["cutting_attitude"] = attitudeJson(t.cutting_attitude);
    } else {
      o["cutting_attitude"] = nullptr;
    }
    o["energy_Wh"] = tidy(t.energy_Wh);
    o["energy_by_phase_Wh"] = energyJson(t.energy_by_phase_Wh);
    o["piece_final_position_m"] = t.piece_final_W_m ? vec3Json(*t.piece_final_W_m) : nullptr;
    o["piece_min_line_distance_m"] = opt(t.piece_min_line_distance_m);
    o["piece_hit_line_s"] = opt(t.piece_hit_line_s);
    if (!t.cut_blades.empty()) o["blades"] = bladesJson(sc, t.cut_blades);  // several blades, as summary.cut's
    targets.push_back(o);
  }
  job["targets_total"] = j.targets.size();
  job["targets_cut"] = cut;
  job["job_time_s"] = opt(j.finished_s);
  job["energy_Wh"] = tidy(j.energy_Wh);
  job["energy_by_phase_Wh"] = energyJson(j.energy_by_phase_Wh);
  job["battery_capacity_Wh"] = j.battery_capacity_Wh;
  job["battery_used_fraction"] = tidy(j.energy_Wh / j.battery_capacity_Wh);
  job["line_clearance_m"] = j.has_line ? nlohmann::ordered_json(j.line_clearance_m) : nullptr;
  job["min_line_distance_m"] = opt(j.min_line_distance_m);
  job["min_line_distance_time_s"] = opt(j.min_line_distance_s);
  job["pieces_clear_of_line"] = !pieceHitLine(j);
  nlohmann::ordered_json hits = nlohmann::ordered_json::array();
  for (const TargetReport& t : j.targets) {
    if (t.piece_hit_line_s) {
      hits.push_back({{"branch", t.branch}, {"time_s", tidy(*t.piece_hit_line_s)},
                      {"min_distance_m", opt(t.piece_min_line_distance_m)}});
    }
  }
  job["piece_hit_line"] = hits;
  job["robot_tree_contact_time_s"] = opt(j.tree_contact_s);
  job["robot_tree_contact_samples"] = j.tree_contact_samples;
  job["robot_piece_contact_time_s"] = opt(j.piece_contact_s);
  nlohmann::ordered_json routes = nlohmann::ordered_json::array();
  for (const auto& route : j.routes_W_m) {
    nlohmann::ordered_json pts = nlohmann::ordered_json::array();
    for (const Eigen::Vector3d& p : route) pts.push_back(vec3Json(p));
    routes.push_back(pts);
  }
  job["routes_m"] = routes;
  job["targets"] = targets;
  return job;
}

/// The job's checks (pruning jobs; each only when the scenario sets it).
void addJobChecks(nlohmann::ordered_json& checks, const ChecksConfig& c, const RunResult& r) {
  if (!r.job) return;
  const JobReport& j = *r.job;
  if (c.all_targets_cut) {
    const bool v = allTargetsCut(j, r);
    checks.push_back({{"name", "all_targets_cut"}, {"passed", v == *c.all_targets_cut}, {"value", v}, {"limit", *c.all_targets_cut}});
  }
  if (c.min_line_distance_m) {
    // No line: nothing to come near.
    const double d = j.min_line_distance_m.value_or(std::numeric_limits<double>::infinity());
    checks.push_back({{"name", "min_line_distance_m"}, {"passed", d >= *c.min_line_distance_m},
                      {"value", j.min_line_distance_m ? nlohmann::ordered_json(tidy(d)) : nullptr},
                      {"limit", *c.min_line_distance_m}});
  }
  if (c.pieces_clear_of_line) {
    const bool v = !pieceHitLine(j);
    checks.push_back({{"name", "pieces_clear_of_line"}, {"passed", v == *c.pieces_clear_of_line}, {"value", v},
                      {"limit", *c.pieces_clear_of_line}});
  }
  if (c.robot_clear_of_tree) {
    const bool v = !j.tree_contact_s;
    checks.push_back({{"name", "robot_clear_of_tree"}, {"passed", v == *c.robot_clear_of_tree}, {"value", v},
                      {"limit", *c.robot_clear_of_tree}});
  }
  if (c.max_job_time_s) {
    checks.push_back({{"name", "max_job_time_s"}, {"passed", j.finished_s && *j.finished_s <= *c.max_job_time_s},
                      {"value", optTidy(j.finished_s)}, {"limit", *c.max_job_time_s}});
  }
  addLimitCheck(checks, "max_energy_Wh", c.max_energy_Wh, j.energy_Wh);
}

/// The scenario's `checks:` evaluated on the run.
nlohmann::ordered_json checksJson(const Scenario& sc, const RunResult& r, const CutOutcome& outcome,
                                  const std::string& exit_status) {
  const bool attempted = outcome.attempted, success = outcome.success;
  const std::optional<double>& duration = outcome.duration_s;
  auto opt = optTidy;
  nlohmann::ordered_json checks = nlohmann::ordered_json::array();
  const ChecksConfig& c = sc.checks;
  if (c.exit_status) {
    checks.push_back({{"name", "exit_status"}, {"passed", r.exit_status == *c.exit_status},
                      {"value", exit_status}, {"limit", nameOf(kExitStatusNames, *c.exit_status)}});
  }
  if (c.cut_success) {
    checks.push_back({{"name", "cut_success"}, {"passed", *c.cut_success == success},
                      {"value", success}, {"limit", *c.cut_success}});
  }
  addLimitCheck(checks, "max_abs_roll_deg", c.max_abs_roll_deg, r.attitude.max_abs_roll_deg);
  addLimitCheck(checks, "max_abs_pitch_deg", c.max_abs_pitch_deg, r.attitude.max_abs_pitch_deg);
  addLimitCheck(checks, "max_abs_yaw_error_deg", c.max_abs_yaw_error_deg, r.attitude.max_abs_yaw_error_deg);
  addLimitCheck(checks, "max_rms_roll_error_deg", c.max_rms_roll_error_deg, r.attitude.rms_roll_error_deg);
  addLimitCheck(checks, "max_rms_pitch_error_deg", c.max_rms_pitch_error_deg, r.attitude.rms_pitch_error_deg);
  addLimitCheck(checks, "max_rms_yaw_error_deg", c.max_rms_yaw_error_deg, r.attitude.rms_yaw_error_deg);
  if (c.cut_failure) {
    const cutting::CutFailure got = attempted ? r.cut->failure : cutting::CutFailure::None;
    checks.push_back({{"name", "cut_failure"}, {"passed", got == *c.cut_failure}, {"value", cutting::toString(got)},
                      {"limit", cutting::toString(*c.cut_failure)}});
  }
  if (c.max_cutting_abs_roll_deg || c.max_cutting_abs_pitch_deg) {
    const bool have = r.cutting_attitude && r.cutting_attitude->samples > 0;
    if (c.max_cutting_abs_roll_deg) {
      checks.push_back({{"name", "max_cutting_abs_roll_deg"},
                        {"passed", have && r.cutting_attitude->max_abs_roll_deg <= *c.max_cutting_abs_roll_deg},
                        {"value", have ? nlohmann::ordered_json(tidy(r.cutting_attitude->max_abs_roll_deg)) : nullptr},
                        {"limit", *c.max_cutting_abs_roll_deg}});
    }
    if (c.max_cutting_abs_pitch_deg) {
      checks.push_back({{"name", "max_cutting_abs_pitch_deg"},
                        {"passed", have && r.cutting_attitude->max_abs_pitch_deg <= *c.max_cutting_abs_pitch_deg},
                        {"value", have ? nlohmann::ordered_json(tidy(r.cutting_attitude->max_abs_pitch_deg)) : nullptr},
                        {"limit", *c.max_cutting_abs_pitch_deg}});
    }
  }
  addLimitCheck(checks, "max_eso_rms_error_radps2", c.max_eso_rms_error_radps2, r.eso_rms_error_radps2.maxCoeff());
  if (c.max_cut_duration_s) {
    // No completed cut: a bound on its duration is not met.
    checks.push_back({{"name", "max_cut_duration_s"}, {"passed", duration && *duration <= *c.max_cut_duration_s},
                      {"value", opt(duration)}, {"limit", *c.max_cut_duration_s}});
  }
  addJobChecks(checks, c, r);
  // A run that ended badly (and was not meant to) met none of its bounds: what it recorded stops
  // where it failed. The exit_status check judges the ending itself.
  const bool meant = c.exit_status == r.exit_status;
  if (r.exit_status != ExitStatus::Completed && !meant) {
    for (auto& chk : checks) {
      if (chk["name"] != "exit_status") chk["passed"] = false;
    }
  }
  return checks;
}

}  // namespace

std::pair<std::string, nlohmann::ordered_json> jobTargetOutcome(const TargetReport& t, const RunResult& r) {
  return targetOutcome(t, r);
}

double tidyNumber(double x) { return tidy(x); }

nlohmann::ordered_json buildSummary(const Scenario& sc, const RunResult& r) {
  nlohmann::ordered_json s;
  s["scenario"] = sc.name;
  s["controller"] = nameOf(kControllerTypeNames, sc.controller.type);
  if (!r.controller_law.empty()) s["controller_law"] = r.controller_law;  // a plugin's or a Python law's own name
  s["seed"] = sc.seed;
  const std::string exit_status = toString(r.exit_status);
  s["exit_status"] = exit_status;
  s["exit_reason"] = r.exit_reason.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.exit_reason);
  s["mission"] = sc.mission.type;
  s["sim_time_s"] = tidy(r.sim_time_s);
  s["wall_time_s"] = tidy(r.wall_time_s);
  s["real_time_factor"] = tidy(r.real_time_factor);
  s["physics_rate_hz"] = sc.physics.rate_hz;
  s["controller_rate_hz"] = sc.controller.rate_hz;
  const CutOutcome outcome = cutOutcome(r);
  s["cut"] = cutJson(sc, r, outcome);
  nlohmann::ordered_json phases = nlohmann::ordered_json::array();
  for (const auto& [name, start_s] : r.phases) phases.push_back({{"phase", name}, {"start_s", tidy(start_s)}});
  s["phases"] = phases;
  s["attitude"] = attitudeSection(r);
  s["eso"] = {{"rms_error_roll_radps2", tidy(r.eso_rms_error_radps2[0])},
              {"rms_error_pitch_radps2", tidy(r.eso_rms_error_radps2[1])},
              {"rms_error_yaw_radps2", tidy(r.eso_rms_error_radps2[2])}};
  s["position"] = {{"rms_error_m", tidy(r.rms_position_error_m)},
                   {"final_error_m", tidy(r.final_position_error_m)},
                   {"mean_collective_last_1s_N", tidy(r.hover_collective_N)},
                   {"mean_thrust_last_1s_N", tidy(r.hover_thrust_N)}};
  if (r.job) s["job"] = jobJson(sc, r, *r.job);
  const nlohmann::ordered_json checks = checksJson(sc, r, outcome, exit_status);
  bool passed = r.exit_status == ExitStatus::Completed || sc.checks.exit_status == r.exit_status;
  for (const auto& chk : checks) passed = passed && chk["passed"].get<bool>();
  s["checks"] = checks;
  s["passed"] = passed;
  s["skyprune_version"] = {{"version", skyprune::version()}, {"commit", skyprune::gitCommit()}};  // which build wrote it
  return s;
}

}  // namespace skyprune::sim
