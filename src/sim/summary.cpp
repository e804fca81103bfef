#include "sim/summary.h"

#include "sim/simulation.h"

#include <cmath>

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

}  // namespace

nlohmann::ordered_json buildSummary(const Scenario& sc, const RunResult& r) {
  nlohmann::ordered_json s;
  s["scenario"] = sc.name;
  s["controller"] = sc.controller.type;
  s["seed"] = sc.seed;
  s["exit_status"] = r.exit_status;
  s["exit_reason"] = r.exit_reason.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.exit_reason);
  s["mission"] = sc.mission.type;
  s["sim_time_s"] = tidy(r.sim_time_s);
  s["wall_time_s"] = tidy(r.wall_time_s);
  s["real_time_factor"] = tidy(r.real_time_factor);
  s["physics_rate_hz"] = sc.physics.rate_hz;
  s["controller_rate_hz"] = sc.controller.rate_hz;

  // No cut in a flight-only mission: the block is present with nothing attempted.
  nlohmann::ordered_json cut;
  cut["attempted"] = false;
  cut["success"] = false;
  cut["contact_time_s"] = nullptr;
  cut["separation_time_s"] = nullptr;
  cut["cut_duration_s"] = nullptr;
  cut["separation"] = nullptr;
  cut["failure"] = nullptr;
  cut["peak_cutting_force_N"] = 0.0;
  cut["min_blade_speed_radps"] = nullptr;
  s["cut"] = cut;

  nlohmann::ordered_json att = attitudeJson(r.attitude);
  nlohmann::ordered_json cutting;
  for (const char* k : {"max_abs_roll_deg", "max_abs_pitch_deg", "max_abs_yaw_error_deg", "rms_roll_error_deg",
                        "rms_pitch_error_deg", "rms_yaw_error_deg"}) {
    cutting[k] = nullptr;  // no cutting phase in this run
  }
  att["cutting"] = cutting;
  s["attitude"] = att;

  s["eso"] = {{"rms_error_roll_radps2", tidy(r.eso_rms_error_radps2[0])},
              {"rms_error_pitch_radps2", tidy(r.eso_rms_error_radps2[1])},
              {"rms_error_yaw_radps2", tidy(r.eso_rms_error_radps2[2])}};
  s["position"] = {{"rms_error_m", tidy(r.rms_position_error_m)},
                   {"final_error_m", tidy(r.final_position_error_m)},
                   {"mean_collective_last_1s_N", tidy(r.hover_collective_N)},
                   {"mean_thrust_last_1s_N", tidy(r.hover_thrust_N)}};

  nlohmann::ordered_json checks = nlohmann::ordered_json::array();
  const ChecksConfig& c = sc.checks;
  if (c.exit_status) {
    checks.push_back({{"name", "exit_status"}, {"passed", r.exit_status == *c.exit_status},
                      {"value", r.exit_status}, {"limit", *c.exit_status}});
  }
  if (c.cut_success) {
    checks.push_back({{"name", "cut_success"}, {"passed", *c.cut_success == false},
                      {"value", false}, {"limit", *c.cut_success}});
  }
  addLimitCheck(checks, "max_abs_roll_deg", c.max_abs_roll_deg, r.attitude.max_abs_roll_deg);
  addLimitCheck(checks, "max_abs_pitch_deg", c.max_abs_pitch_deg, r.attitude.max_abs_pitch_deg);
  addLimitCheck(checks, "max_abs_yaw_error_deg", c.max_abs_yaw_error_deg, r.attitude.max_abs_yaw_error_deg);
  addLimitCheck(checks, "max_rms_roll_error_deg", c.max_rms_roll_error_deg, r.attitude.rms_roll_error_deg);
  addLimitCheck(checks, "max_rms_pitch_error_deg", c.max_rms_pitch_error_deg, r.attitude.rms_pitch_error_deg);
  addLimitCheck(checks, "max_rms_yaw_error_deg", c.max_rms_yaw_error_deg, r.attitude.rms_yaw_error_deg);
  if (c.max_cut_duration_s) {
    // No cut happened: a bound on its duration cannot be met.
    checks.push_back({{"name", "max_cut_duration_s"}, {"passed", false}, {"value", nullptr}, {"limit", *c.max_cut_duration_s}});
  }
  bool passed = r.exit_status == "completed" || (c.exit_status && *c.exit_status == r.exit_status);
  for (const auto& chk : checks) passed = passed && chk["passed"].get<bool>();
  s["checks"] = checks;
  s["passed"] = passed;
  return s;
}

}  // namespace skyprune::sim
