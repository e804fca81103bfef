// The paper's simulation section reproduced on the shipped scenarios (label: scenario).
//
// Each test runs whole closed-loop simulations of scenarios/paper_*.yaml with the three controllers
// and asserts the ordering the paper reports (docs/model.md section 11), computed from every control
// tick of the telemetry.
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

using namespace skyprune::sim;

namespace {

const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;
constexpr double kRadToDeg = 180.0 / M_PI;

struct FlownRun {
  RunResult result;
  std::vector<TelemetryRow> rows;
};

FlownRun fly(const std::string& scenario, const std::string& controller) {
  Scenario s = loadScenario(kRoot / "scenarios" / scenario, {"controller.type=" + controller});
  FlownRun run;
  RunOptions o;
  o.on_sample = [&run](const TelemetryRow& r) { run.rows.push_back(r); };
  run.result = runScenario(s, o);
  return run;
}

/// RMS of the attitude error on one axis over the whole run, degrees.
double rmsError_deg(const FlownRun& run, int axis) {
  double sum = 0.0;
  for (const TelemetryRow& r : run.rows) {
    double e = r.euler_rad[axis] - r.euler_ref_rad[axis];
    if (axis == 2) e = std::remainder(e, 2.0 * M_PI);
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(run.rows.size())) * kRadToDeg;
}

/// Overshoot of a step response past its final reference, in percent of the step.
double overshoot_pct(const FlownRun& run, int axis) {
  const double final_ref = run.rows.back().euler_ref_rad[axis];
  double peak = 0.0;
  for (const TelemetryRow& r : run.rows) peak = std::max(peak, std::copysign(1.0, final_ref) * r.euler_rad[axis]);
  return (peak - std::abs(final_ref)) / std::abs(final_ref) * 100.0;
}

double meanOver(const FlownRun& run, double t0, double t1, const std::function<double(const TelemetryRow&)>& f) {
  double sum = 0.0;
  int n = 0;
  for (const TelemetryRow& r : run.rows) {
    if (r.t_s >= t0 && r.t_s < t1) {
      sum += f(r);
      ++n;
    }
  }
  return sum / n;
}

const char* kAxis[3] = {"roll", "pitch", "yaw"};

}  // namespace

TEST(PaperScenarioTest, StepsAreTrackedWithoutOvershootByNftsmAndMpc) {
  // The paper: "NFTSM and MPC both track without overshoot". 2 % leaves room for sensor noise.
  constexpr double kMaxOvershoot_pct = 2.0;
  // Settled: within 2 % of the step 2 s after it.
  constexpr double kSettledFraction = 0.02;
  for (const char* controller : {"nftsm", "mpc"}) {
    const FlownRun run = fly("paper_step.yaml", controller);
    ASSERT_EQ(run.result.exit_status, ExitStatus::Completed);
    for (int axis = 0; axis < 3; ++axis) {
      SCOPED_TRACE(std::string(controller) + " " + kAxis[axis]);
      EXPECT_LT(overshoot_pct(run, axis), kMaxOvershoot_pct);
      const double ref = run.rows.back().euler_ref_rad[axis];
      EXPECT_NEAR(run.rows.back().euler_rad[axis], ref, kSettledFraction * std::abs(ref));
    }
  }
}

TEST(PaperScenarioTest, OnTheSineNftsmTracksBetterThanMpcAndPid) {
  const FlownRun nftsm = fly("paper_sine.yaml", "nftsm");
  const FlownRun mpc = fly("paper_sine.yaml", "mpc");
  const FlownRun pid = fly("paper_sine.yaml", "pid");
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE(kAxis[axis]);
    EXPECT_LT(rmsError_deg(nftsm, axis), rmsError_deg(mpc, axis));
    EXPECT_LT(rmsError_deg(nftsm, axis), rmsError_deg(pid, axis));
  }
}

TEST(PaperScenarioTest, UnderDisturbanceEsoNftsmIsAtLeastThreeTimesBetter) {
  // The paper: the ESO-NFTSM rejects the disturbance torque, MPC (no estimate) does not.
  constexpr double kMinRatio = 3.0;
  for (const char* scenario : {"paper_disturbance.yaml", "paper_inertia_error.yaml"}) {
    const FlownRun nftsm = fly(scenario, "nftsm");
    const FlownRun mpc = fly(scenario, "mpc");
    const FlownRun pid = fly(scenario, "pid");
    for (int axis = 0; axis < 3; ++axis) {
      SCOPED_TRACE(std::string(scenario) + " " + kAxis[axis]);
      const double e = rmsError_deg(nftsm, axis);
      EXPECT_GT(rmsError_deg(mpc, axis), kMinRatio * e);
      EXPECT_GT(rmsError_deg(pid, axis), kMinRatio * e);
    }
  }
}

TEST(PaperScenarioTest, EsoEstimateFollowsTheTrueDisturbanceAfterATorqueStep) {
  // paper_disturbance steps the torque on roll at 2.5 s, pitch at 3.5 s, yaw at 4.5 s. 0.2 s after
  // each step the estimate is within 10 % of the step in the true lumped disturbance (both
  // averaged over +-10 ms: z3 carries sensor noise through omega_o^3).
  constexpr double kWithin_s = 0.2;
  constexpr double kTolerance = 0.10;
  constexpr double kWindow_s = 0.01;
  const FlownRun run = fly("paper_disturbance.yaml", "nftsm");
  const double step_times[3] = {2.5, 3.5, 4.5};
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE(kAxis[axis]);
    const double t0 = step_times[axis];
    const auto truth = [axis](const TelemetryRow& r) { return r.dist_true[axis]; };
    const auto estimate = [axis](const TelemetryRow& r) { return r.eso_dist[axis]; };
    const double before = meanOver(run, t0 - 0.1, t0, truth);
    const double t = t0 + kWithin_s;
    const double after_true = meanOver(run, t - kWindow_s, t + kWindow_s, truth);
    const double after_est = meanOver(run, t - kWindow_s, t + kWindow_s, estimate);
    const double jump = after_true - before;
    ASSERT_GT(std::abs(jump), 0.5) << "the torque step should move the true disturbance";
    EXPECT_NEAR(after_est, after_true, kTolerance * std::abs(jump));
  }
}

TEST(FlightScenarioTest, TakeOffAndHoverNeedsMgOfThrust) {
  // Physics check: at steady hover the rotors' thrust carries the weight. 0.5 % of m g.
  constexpr double kThrustTolerance = 0.005;
  for (const char* controller : {"nftsm", "mpc", "pid"}) {
    SCOPED_TRACE(controller);
    const Scenario s = loadScenario(kRoot / "scenarios/takeoff_hover.yaml", {std::string("controller.type=") + controller});
    const RunResult r = runScenario(s);
    ASSERT_EQ(r.exit_status, ExitStatus::Completed);
    const double mg = s.robot.mass_kg * s.physics.gravity_mps2;
    EXPECT_NEAR(r.hover_thrust_N, mg, kThrustTolerance * mg);
    EXPECT_LT(r.final_position_error_m, 0.05);
    EXPECT_TRUE(r.checks_passed);
  }
}

TEST(FlightScenarioTest, StraightPathIsFlownAtItsSpeedInWind) {
  const Scenario s = loadScenario(kRoot / "scenarios/straight_path.yaml");
  FlownRun run;
  RunOptions o;
  o.on_sample = [&run](const TelemetryRow& r) { run.rows.push_back(r); };
  run.result = runScenario(s, o);
  ASSERT_EQ(run.result.exit_status, ExitStatus::Completed);
  EXPECT_LT(run.result.final_position_error_m, 0.1);
  EXPECT_LT(run.result.rms_position_error_m, 0.2);
  // Mid-path the ground speed matches the set speed within 10 %.
  const double speed = meanOver(run, 8.0, 10.0, [](const TelemetryRow& r) { return r.v_W_mps.head<2>().norm(); });
  EXPECT_NEAR(speed, s.mission.path_speed_mps, 0.1 * s.mission.path_speed_mps);
}
