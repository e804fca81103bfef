// The loop as a whole on short runs: outputs, determinism, exit statuses.
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace skyprune::sim;

namespace {

const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;

Scenario inlineScenario(const std::string& body) {
  return parseScenario("robot: " + (kRoot / "assets/robots/pruner.yaml").string() + "\n" + body, "inline.yaml",
                       kRoot / "scenarios", {});
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::filesystem::path freshDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("skyprune_test_" + name);
  std::filesystem::remove_all(d);
  return d;
}

constexpr const char* kShortStep =
    "name: short_step\nduration_s: 1.5\nseed: 7\n"
    "initial: {position_m: [0, 0, 10]}\nmission: {type: tracking, hover_point_m: [0, 0, 10]}\n"
    "reference:\n  roll: {type: step, value_rad: 0.1, at_s: 0.2}\n"
    "disturbance:\n  torque_steps: [{start_s: 0.8, torque_Nm: [1.0, -1.0, 0.2]}]\n";

}  // namespace

TEST(SimulationTest, WritesTheContractFilesAndNoTemporaries) {
  const auto dir = freshDir("files");
  const RunResult r = runScenario(inlineScenario(kShortStep), {dir, {}, {}, {}, {}});
  EXPECT_EQ(r.exit_status, ExitStatus::Completed);
  for (const char* f : {"telemetry.csv", "summary.json", "scenario.yaml"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  }
  const auto summary = nlohmann::json::parse(slurp(dir / "summary.json"));
  EXPECT_EQ(summary["scenario"], "short_step");
  EXPECT_EQ(summary["exit_status"], "completed");
  EXPECT_TRUE(summary["attitude"].contains("cutting"));
  // The expanded scenario runs again as it is.
  EXPECT_NO_THROW(loadScenario(dir / "scenario.yaml"));
  // 1.5 s at 100 Hz telemetry: 150 rows and a header.
  const std::string csv = slurp(dir / "telemetry.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 151);
}

TEST(SimulationTest, SameScenarioAndSeedGiveTheSameBytes) {
  const auto a = freshDir("det_a"), b = freshDir("det_b");
  const Scenario s = inlineScenario(kShortStep);
  runScenario(s, {a, {}, {}, {}, {}});
  runScenario(s, {b, {}, {}, {}, {}});
  EXPECT_EQ(slurp(a / "telemetry.csv"), slurp(b / "telemetry.csv"));
  EXPECT_EQ(slurp(a / "scenario.yaml"), slurp(b / "scenario.yaml"));
  auto ja = nlohmann::json::parse(slurp(a / "summary.json"));
  auto jb = nlohmann::json::parse(slurp(b / "summary.json"));
  for (auto* j : {&ja, &jb}) {
    j->erase("wall_time_s");
    j->erase("real_time_factor");
  }
  EXPECT_EQ(ja.dump(), jb.dump());
}

TEST(SimulationTest, AnotherSeedGivesOtherNoise) {
  const auto a = freshDir("seed_a"), b = freshDir("seed_b");
  Scenario s = inlineScenario(kShortStep);
  runScenario(s, {a, {}, {}, {}, {}});
  s.seed = 8;
  runScenario(s, {b, {}, {}, {}, {}});
  EXPECT_NE(slurp(a / "telemetry.csv"), slurp(b / "telemetry.csv"));
}

TEST(SimulationTest, LevelHoverStaysLevelWithEveryController) {
  // Tolerance: sensor noise (0.5 mrad attitude, 2 mrad/s gyro) keeps the truth within a few
  // hundredths of a degree; 0.5 deg would mean the loop itself is wrong.
  constexpr double kMaxTilt_deg = 0.5;
  for (const ControllerType type : {ControllerType::Nftsm, ControllerType::Mpc, ControllerType::Pid}) {
    SCOPED_TRACE(nameOf(kControllerTypeNames, type));
    Scenario s = inlineScenario("name: hover\nduration_s: 2.0\ninitial: {position_m: [0, 0, 5]}\n"
                                "mission: {type: hover, hover_point_m: [0, 0, 5]}\n");
    s.controller.type = type;
    const RunResult r = runScenario(s);
    EXPECT_EQ(r.exit_status, ExitStatus::Completed);
    EXPECT_LT(r.attitude.max_abs_roll_deg, kMaxTilt_deg);
    EXPECT_LT(r.attitude.max_abs_pitch_deg, kMaxTilt_deg);
    EXPECT_LT(r.final_position_error_m, 0.05);
  }
}

TEST(SimulationTest, AnOverwhelmingTorqueEndsAsCrashedNotAsACrash) {
  // 60 N m on roll is twice the roll authority: the airframe must flip, and the run say so.
  Scenario s = inlineScenario("name: flip\nduration_s: 3.0\ninitial: {position_m: [0, 0, 30]}\n"
                              "mission: {type: tracking, hover_point_m: [0, 0, 30]}\n"
                              "disturbance:\n  torque_steps: [{start_s: 0.1, torque_Nm: [60, 0, 0]}]\n"
                              "checks: {exit_status: completed}\n");
  const RunResult r = runScenario(s);
  EXPECT_EQ(r.exit_status, ExitStatus::Crashed);
  EXPECT_LT(r.sim_time_s, 3.0);
  EXPECT_FALSE(r.checks_passed);
  EXPECT_EQ(r.summary["exit_status"], "crashed");
}

TEST(SimulationTest, ChecksAreEvaluatedIntoTheSummary) {
  Scenario s = inlineScenario(std::string(kShortStep) + "checks: {max_abs_roll_deg: 0.01, exit_status: completed}\n");
  const RunResult r = runScenario(s);
  ASSERT_EQ(r.summary["checks"].size(), 2u);
  EXPECT_TRUE(r.summary["checks"][0]["passed"].get<bool>());   // exit_status
  EXPECT_FALSE(r.summary["checks"][1]["passed"].get<bool>());  // a 0.1 rad step exceeds 0.01 deg
  EXPECT_FALSE(r.summary["passed"].get<bool>());
}

TEST(SimulationTest, MissingMeshIsAnAssetErrorBeforeAnyOutput) {
  Scenario s = inlineScenario("name: nomesh\nduration_s: 0.1\n");
  s.robot.mesh = (kRoot / "assets/meshes/missing.obj").string();
  const auto dir = freshDir("nomesh");
  EXPECT_ANY_THROW(runScenario(s, {dir, {}, {}, {}, {}}));
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
}

TEST(SimulationTest, DuctFeedSharesYawAndIsCancelledByFeedForward) {
  // 6 N of duct feed (docs/model.md section 10) while hovering: the yaw split hands part of the yaw to
  // the ducts (gamma < 1) and the position loop holds the point against the push.
  Scenario s = inlineScenario("name: ducts\nduration_s: 4.0\ninitial: {position_m: [0, 0, 5]}\n"
                              "mission: {type: hover, hover_point_m: [0, 0, 5], duct_feed_N: 6.0}\n"
                              "reference:\n  yaw: {type: step, value_rad: 0.1, at_s: 1.0}\n");
  double gamma_min = 1.0, ducts_sum_N = 0.0;
  RunOptions o;
  o.on_sample = [&](const TelemetryRow& r) {
    gamma_min = std::min(gamma_min, r.gamma);
    ducts_sum_N = r.duct_left_N + r.duct_right_N;
  };
  const RunResult r = runScenario(s, o);
  EXPECT_EQ(r.exit_status, ExitStatus::Completed);
  EXPECT_LT(gamma_min, 0.9);
  EXPECT_NEAR(ducts_sum_N, 6.0, 0.3);  // the feed reaches the ducts (lag settled)
  EXPECT_LT(r.final_position_error_m, 0.1);
  EXPECT_LT(r.attitude.max_abs_yaw_error_deg, 6.0);
}

