// sim::Simulation as a library: stepped by hand, inspected, reset, with observers and with a law
// the caller brings. The stepped run must be the command line's run, tick for tick.
#include "control/attitude_controller.h"
#include "sim/config_io.h"
#include "sim/observers.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

using namespace skyprune;
using namespace skyprune::sim;

namespace {

const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;

Scenario scenario(const std::string& file, std::vector<std::string> sets = {}) {
  return loadScenario(kRoot / "scenarios" / file, sets);
}

/// Collects every control tick's row.
struct Rows final : Observer {
  std::vector<TelemetryRow> rows;
  void onSample(const Simulation& sim) override { rows.push_back(sim.state().sample); }
};

int tempMeshFolders() {
  int n = 0;
  const std::string prefix = "skyprune-meshes-" + std::to_string(::getpid()) + "-";
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path())) {
    if (e.path().filename().string().rfind(prefix, 0) == 0) ++n;
  }
  return n;
}

/// A law that gives no torque until it throws at t_fail_s.
class FailingLaw final : public control::AttitudeController {
 public:
  explicit FailingLaw(double t_fail_s) : t_fail_s_(t_fail_s) {}
  void reset(const control::AttitudeObservation&) override {}
  Eigen::Vector3d update(const control::AttitudeObservation& obs) override {
    if (obs.t_s >= t_fail_s_) throw std::runtime_error("gain table has no entry");
    return Eigen::Vector3d::Zero();
  }
  const char* name() const override { return "failing"; }

 private:
  double t_fail_s_;
};

/// A law that gives no torque and records what 1e-300 * 1e-10 (a subnormal, 1e-310) comes to
/// inside the step.
class SubnormalProbe final : public control::AttitudeController {
 public:
  void reset(const control::AttitudeObservation&) override {}
  Eigen::Vector3d update(const control::AttitudeObservation&) override {
    volatile double tiny = 1e-300;
    inside_step = tiny * 1e-10;
    return Eigen::Vector3d::Zero();
  }
  const char* name() const override { return "subnormal_probe"; }
  double inside_step = -1.0;
};

}  // namespace

TEST(SimulationSteppingTest, SteppedByHandIsTheCommandLinesRun) {
  const Scenario sc = scenario("paper_step.yaml", {"duration_s=1.0"});
  std::vector<TelemetryRow> expected;
  RunOptions o;
  o.on_sample = [&](const TelemetryRow& r) { expected.push_back(r); };
  runScenario(sc, o);

  Simulation sim(sc);
  Rows rows;
  sim.addObserver(rows, sim.controlDivisor());
  EXPECT_EQ(sim.state().tick, 0);
  EXPECT_FALSE(sim.done());
  while (!sim.done()) sim.step();
  ASSERT_EQ(rows.rows.size(), expected.size());
  for (std::size_t i = 0; i < rows.rows.size(); ++i) {
    ASSERT_EQ(rows.rows[i].t_s, expected[i].t_s);
    ASSERT_EQ(rows.rows[i].euler_rad, expected[i].euler_rad) << "row " << i;
    ASSERT_EQ(rows.rows[i].torque_cmd_Nm, expected[i].torque_cmd_Nm) << "row " << i;
  }
  EXPECT_EQ(sim.state().exit_status, ExitStatus::Completed);
  EXPECT_EQ(sim.state().tick, sim.totalTicks());
}

TEST(SimulationSteppingTest, AdvanceToStopsAtTheNearestTickAndTheStateIsInspectable) {
  const Scenario sc = scenario("paper_cut_45mm.yaml");
  Simulation sim(sc);
  sim.advanceTo(0.5);
  EXPECT_EQ(sim.state().tick, std::llround(0.5 * sc.physics.rate_hz));
  EXPECT_FALSE(sim.done());
  ASSERT_NE(sim.cutStatus(), nullptr);
  EXPECT_FALSE(sim.cutStatus()->contact);  // still at the stand-off, settling
  EXPECT_STREQ(sim.state().sample.phase, "settle");
  // Hovering at the stand-off: within 5 cm of where the mission holds it.
  EXPECT_LT((sim.state().truth.p_WB_m - sim.state().targets.p_ref_W_m).norm(), 0.05);
  sim.advanceTo(0.5);  // already there: nothing happens
  EXPECT_EQ(sim.state().tick, std::llround(0.5 * sc.physics.rate_hz));
}

TEST(SimulationSteppingTest, ResetRunsTheSameTicksAgainAndANewSeedOthers) {
  const Scenario sc = scenario("paper_disturbance.yaml", {"duration_s=0.5"});
  Simulation sim(sc);
  sim.advanceTo(0.5);
  const physics::BodyState first = sim.state().truth;
  sim.reset();
  EXPECT_EQ(sim.state().tick, 0);
  sim.advanceTo(0.5);
  EXPECT_EQ(sim.state().truth.p_WB_m, first.p_WB_m);
  EXPECT_EQ(sim.state().truth.q_WB.coeffs(), first.q_WB.coeffs());
  sim.reset(sc.seed + 1);  // other sensor noise: another trajectory
  sim.advanceTo(0.5);
  EXPECT_NE(sim.state().truth.q_WB.coeffs(), first.q_WB.coeffs());
}

TEST(SimulationSteppingTest, TheCutsTemporaryMeshesGoWithTheSimulation) {
  const int before = tempMeshFolders();
  {
    Simulation sim(scenario("paper_cut_45mm.yaml"));
    sim.advanceTo(0.01);
    EXPECT_EQ(tempMeshFolders(), before + 1);
  }
  EXPECT_EQ(tempMeshFolders(), before);
  // A mesh that cannot be read: the error, and no folder left behind.
  EXPECT_ANY_THROW(Simulation(scenario("paper_cut_45mm.yaml", {"branch.mesh=" + (kRoot / "README.md").string()})));
  EXPECT_EQ(tempMeshFolders(), before);
}

TEST(SimulationSteppingTest, ALawThatThrowsEndsTheRunWithItsOwnStatus) {
  SimulationOptions options;
  options.controller = std::make_unique<FailingLaw>(0.2);
  Simulation sim(scenario("paper_step.yaml"), std::move(options));
  Rows rows;
  sim.addObserver(rows, sim.controlDivisor());
  while (!sim.done()) sim.step();
  EXPECT_EQ(sim.state().exit_status, ExitStatus::ControllerError);
  EXPECT_NE(sim.state().exit_reason.find("gain table has no entry"), std::string::npos) << sim.state().exit_reason;
  EXPECT_NE(sim.state().exit_reason.find("failing"), std::string::npos);
  // The ticks before the failure were run and observed: 0.2 s at 500 Hz.
  EXPECT_EQ(rows.rows.size(), 100u);
  EXPECT_EQ(sim.flightStack().law().name(), std::string("failing"));
}

TEST(SimulationSteppingTest, TheLandDetectorHoldsUntilTheRobotHasLiftedOffItsSkids) {
  // takeoff_hover starts on the ground: the CoM rests on the skids ~0.29 m up (the scenario's
  // initial z is 0). The detector holds the observers until the position reading is 10 cm above
  // the resting height, not above z = 0, which the resting robot already is.
  Simulation sim(scenario("takeoff_hover.yaml"));
  const double rest_z_m = sim.state().truth.p_WB_m.z();
  EXPECT_GT(rest_z_m, 0.2);
  sim.step();
  EXPECT_TRUE(sim.flightStack().landed());
  double released_at_z_m = -1.0;
  while (!sim.done() && released_at_z_m < 0.0) {
    sim.step();
    if (!sim.flightStack().landed()) released_at_z_m = sim.state().truth.p_WB_m.z();
  }
  ASSERT_GT(released_at_z_m, 0.0) << "the detector never let go";
  // Released once lifted by 10 cm (position readings: 5 mm noise, 50 Hz, so within 3 cm of it).
  EXPECT_NEAR(released_at_z_m, rest_z_m + 0.1, 0.03);
}


#if defined(__SSE2__) || defined(__aarch64__)
TEST(SimulationSteppingTest, AStepFlushesSubnormalsAndGivesTheCallerItsOwnMode) {
  // Subnormals cost the CPU tens of cycles per operation (a stalled cut's resting branch ran twice
  // as slowly on them), so a step flushes them to zero; the caller's arithmetic keeps them.
  auto probe_owner = std::make_unique<SubnormalProbe>();
  SubnormalProbe* probe = probe_owner.get();
  SimulationOptions options;
  options.controller = std::move(probe_owner);
  Simulation sim(scenario("paper_step.yaml", {"duration_s=0.1"}), std::move(options));
  sim.step();
  EXPECT_EQ(probe->inside_step, 0.0);
  volatile double tiny = 1e-300;
  const double outside = tiny * 1e-10;
  EXPECT_GT(outside, 0.0);
  EXPECT_LT(outside, 1e-305);
}
#endif
