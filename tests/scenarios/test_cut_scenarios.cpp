// Cutting on the shipped scenarios (label: scenario): the paper's cut, the envelope, the failure
// modes, and what allocation switching and the controllers do to the cutting attitude.
#include "assets/procedural_mesh.h"
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace skyprune::sim;
namespace cutting = skyprune::cutting;

namespace {

const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;
constexpr double kRadToDeg = 180.0 / M_PI;

struct Flown {
  RunResult result;
  std::vector<TelemetryRow> rows;
};

Flown fly(const std::string& scenario, const std::vector<std::string>& sets = {}) {
  const Scenario s = loadScenario(kRoot / "scenarios" / scenario, sets);
  Flown f;
  RunOptions o;
  o.on_sample = [&f](const TelemetryRow& r) { f.rows.push_back(r); };
  f.result = runScenario(s, o);
  return f;
}

/// Peak |attitude error| (deg) on an axis over [t0, t1).
double peakError_deg(const Flown& f, int axis, double t0, double t1) {
  double peak = 0.0;
  for (const TelemetryRow& r : f.rows) {
    if (r.t_s >= t0 && r.t_s < t1) peak = std::max(peak, std::abs(r.euler_rad[axis] - r.euler_ref_rad[axis]));
  }
  return peak * kRadToDeg;
}

const cutting::CutStatus& cut(const Flown& f) { return *f.result.cut; }

}  // namespace

TEST(CutScenarioTest, PaperCutSucceedsWithinTheFeedTimeAndHoldsAttitude) {
  const Flown f = fly("paper_cut_45mm.yaml");
  ASSERT_EQ(f.result.exit_status, ExitStatus::Completed);
  ASSERT_TRUE(f.result.cut);
  const cutting::CutStatus& c = cut(f);
  ASSERT_TRUE(c.separated()) << "failure " << cutting::toString(c.failure);
  ASSERT_TRUE(c.first_contact_s && c.separation_s);
  const double duration_s = *c.separation_s - *c.first_contact_s;
  // D/u at the cut (the branch tapers: D there is 4.07 cm) bounds the cut; a snap ends it sooner.
  const double D_cut = c.diameter_m, u = 0.03;
  EXPECT_LE(duration_s, 1.1 * D_cut / u);
  if (c.separation == cutting::Separation::Snapped) {
    EXPECT_LT(duration_s, D_cut / u);
  } else {
    EXPECT_NEAR(duration_s, D_cut / u, 0.1 * D_cut / u);
  }
  // Through the steady cut (after the entry transient) roll and pitch stay within 2 deg.
  const double steady_from = *c.first_contact_s + 0.5, steady_to = *c.separation_s;
  EXPECT_LT(peakError_deg(f, 0, steady_from, steady_to), 2.0);
  EXPECT_LT(peakError_deg(f, 1, steady_from, steady_to), 2.0);
  EXPECT_TRUE(f.result.checks_passed);
  // The cut-off piece fell and lies on the ground (its CoM within a branch radius or so of it).
  ASSERT_TRUE(f.result.free_piece_final_W_m);
  EXPECT_LT(f.result.free_piece_final_W_m->z(), 0.1);
  // The phases came in the mission's order.
  std::vector<std::string> phases;
  for (const auto& p : f.result.phases) phases.push_back(p.first);
  EXPECT_EQ(phases, (std::vector<std::string>{"settle", "spin_up", "advance", "cut", "back_off", "hover"}));
  // The saw did real work: the blade slowed under load and the force is that of a cut.
  EXPECT_LT(*c.min_blade_speed_radps, 0.95 * 928.0);
  EXPECT_GT(c.peak_main_force_N, 3.0);
}

TEST(CutScenarioTest, TheFallingPieceIsReportedWhereItStrikesTheRobot) {
  // The paper cut: the piece leaves the kerf at the separation (the blade then touches both faces,
  // which is no strike) and comes down on the robot within a fall of a few centimetres (0.1 s falls
  // 5 cm): the saw sits right under it.
  const Flown f = fly("paper_cut_45mm.yaml");
  const cutting::CutStatus& c = cut(f);
  ASSERT_TRUE(c.separated() && c.separation_s);
  ASSERT_TRUE(f.result.piece_strike_s) << "the piece fell clear";
  EXPECT_GT(*f.result.piece_strike_s, *c.separation_s);
  EXPECT_LT(*f.result.piece_strike_s, *c.separation_s + 1.0);
  EXPECT_TRUE(f.result.piece_strike_part == "blade" || f.result.piece_strike_part == "airframe")
      << f.result.piece_strike_part;
  EXPECT_EQ(f.result.summary["cut"]["piece_strike_part"].get<std::string>(), f.result.piece_strike_part);
  // A cut that never separates has no piece to fall.
  const Flown stalled = fly("cut_7cm_stall.yaml");
  EXPECT_FALSE(stalled.result.piece_strike_s);
  EXPECT_TRUE(stalled.result.summary["cut"]["piece_strike_time_s"].is_null());
}

TEST(CutScenarioTest, EveryDiameterFromOneToFourAndAHalfCentimetresCutsAtThreeCentimetresPerSecond) {
  for (const char* d : {"0.01", "0.02", "0.03", "0.045"}) {
    SCOPED_TRACE(d);
    const Flown f = fly("paper_cut_45mm.yaml", {std::string("branch.diameter_m=") + d});
    ASSERT_TRUE(f.result.cut);
    EXPECT_TRUE(cut(f).separated()) << "failure " << cutting::toString(cut(f).failure);
  }
}

TEST(CutScenarioTest, EachFailureModeHasItsScenarioAndItsName) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"cut_7cm_stall.yaml", "stall"},        {"cut_fast_stall.yaml", "stall"},
      {"cut_bind_gust.yaml", "bind"},         {"cut_pinch.yaml", "pinch"},
      {"cut_gullet_overload.yaml", "gullet_overload"}, {"cut_missed.yaml", "missed"},
      {"cut_depth_limit.yaml", "depth_limit"}};
  for (const auto& [scenario, failure] : cases) {
    SCOPED_TRACE(scenario);
    const Flown f = fly(scenario);
    ASSERT_TRUE(f.result.cut);
    EXPECT_FALSE(cut(f).separated());
    EXPECT_STREQ(cutting::toString(cut(f).failure), failure.c_str());
    EXPECT_TRUE(cut(f).failure_s.has_value());
    EXPECT_EQ(f.result.exit_status, ExitStatus::Completed);  // the mission backs off and hovers
    EXPECT_EQ(f.rows.back().phase, "hover");
  }
}

TEST(CutScenarioTest, TheKerfFormsAndTheEntryDisturbanceStandsAboveThePreContactBackground) {
  // The sideways cutting force reaches the robot while the kerf forms (docs/model.md section 8):
  // in the second after contact the yaw and roll errors stand well above the second before it, and
  // they settle into a steady cut. The same run with a kerf that holds the blade from its first
  // tenth of a micrometre (the old joint) shows no such entry: the difference is the forming kerf.
  auto entry = [](const Flown& f) {
    const double t_c = *f.result.cut->first_contact_s;
    struct {
      double before_yaw, after_yaw, before_roll, after_roll;
    } e{peakError_deg(f, 2, t_c - 1.0, t_c), peakError_deg(f, 2, t_c, t_c + 1.0),
        peakError_deg(f, 0, t_c - 1.0, t_c), peakError_deg(f, 0, t_c, t_c + 1.0)};
    return e;
  };
  const Flown f = fly("paper_cut_45mm.yaml");
  ASSERT_TRUE(f.result.cut && f.result.cut->separated());
  const auto e = entry(f);
  RecordProperty("yaw_before_after_deg", std::to_string(e.before_yaw) + " " + std::to_string(e.after_yaw));
  RecordProperty("roll_before_after_deg", std::to_string(e.before_roll) + " " + std::to_string(e.after_roll));
  EXPECT_GT(e.after_yaw, 3.0 * e.before_yaw);
  EXPECT_GT(e.after_yaw, 0.2);
  EXPECT_GT(e.after_roll, 1.5 * e.before_roll);
  // Steady by the end of the cut: the last 0.2 s before separation well below the entry's peak.
  const double t_s = *f.result.cut->separation_s;
  EXPECT_LT(peakError_deg(f, 2, t_s - 0.2, t_s), 0.5 * e.after_yaw);

  const Flown held = fly("paper_cut_45mm.yaml", {"robot.saw.kerf_engagement_depth_m=1e-7"});
  ASSERT_TRUE(held.result.cut && held.result.cut->separated());
  const auto h = entry(held);
  EXPECT_LT(h.after_yaw, 0.5 * e.after_yaw);
}

TEST(CutScenarioTest, ANineCentimetreBranchStopsWhereTheHousingMeetsTheWood) {
  // The shipped blade reaches R - flange radius = 75 - 28 = 47 mm: a 9 cm branch is never cut
  // through. With the motor's current doubled, power does not stop it first: the housing does,
  // at that depth less the branch's 2 mm collision skin (physics::kHullMargin_m) and the flange's.
  const Flown f = fly("cut_depth_limit.yaml");
  ASSERT_TRUE(f.result.cut);
  const cutting::CutStatus& c = cut(f);
  EXPECT_FALSE(c.separated());
  EXPECT_STREQ(cutting::toString(c.failure), "depth_limit");
  double deepest_m = 0.0;
  for (const TelemetryRow& r : f.rows) deepest_m = std::max(deepest_m, r.cut_depth_m);
  RecordProperty("deepest_mm", std::to_string(deepest_m * 1e3));
  EXPECT_LE(deepest_m, 0.047 + 0.5e-3);
  EXPECT_GE(deepest_m, 0.047 - 3.5e-3);
  // With the shipped motor (30 A) the same branch is not cut through either.
  const Flown shipped = fly("cut_depth_limit.yaml", {"robot.saw.current_limit_A=30"});
  ASSERT_TRUE(shipped.result.cut);
  EXPECT_FALSE(cut(shipped).separated()) << "failure " << cutting::toString(cut(shipped).failure);
}

TEST(CutScenarioTest, SwitchingOffOrTheBaselinesHoldTheCutWorse) {
  // Pitch through the cut, entry to separation: the quantity the kerf punishes (binding).
  auto cutPitchRms_deg = [](const Flown& f) {
    const double t0 = *f.result.cut->first_contact_s, t1 = *f.result.cut->separation_s;
    double sum = 0.0;
    int n = 0;
    for (const TelemetryRow& r : f.rows) {
      if (r.t_s >= t0 && r.t_s < t1) {
        sum += std::pow((r.euler_rad[1] - r.euler_ref_rad[1]) * kRadToDeg, 2);
        ++n;
      }
    }
    return std::sqrt(sum / n);
  };
  const Flown nftsm = fly("paper_cut_45mm.yaml");
  const Flown off = fly("paper_cut_45mm.yaml", {"allocation_switching=off"});
  const Flown mpc = fly("paper_cut_45mm.yaml", {"controller.type=mpc"});
  const Flown pid = fly("paper_cut_45mm.yaml", {"controller.type=pid"});
  for (const Flown* f : {&nftsm, &off, &mpc, &pid}) ASSERT_TRUE(f->result.cut->separated());
  const double base = cutPitchRms_deg(nftsm);
  EXPECT_GT(cutPitchRms_deg(off), 1.2 * base);
  // MPC has no disturbance estimate. Since the nominal model carries the blade, its 1.5 N m of
  // weight moment is no longer a constant disturbance MPC leaves uncompensated, and MPC's margin
  // shrank from over 5x to 2.3x (0.081 against 0.034 deg RMS): the cut's own torques are what is left.
  // With the feed loop holding the asked speed (the duct thrust follows the cut's resistance, about
  // 1 N between ticks) NFTSM's own RMS rose to 0.052 deg: MPC 1.9x, PID 4.8x of it.
  EXPECT_GT(cutPitchRms_deg(mpc), 1.5 * base);
  EXPECT_GT(cutPitchRms_deg(pid), 3.5 * base);
}

TEST(CutScenarioTest, TheDetectionLagShakesTheRobotAtSeparation) {
  // After separation the controller keeps the pivot's model (pitch gain x6.7) for the sensor's
  // lag on a free airframe: a long lag makes the exit transient far larger than an instant
  // detection does. (Short lags, 20-50 ms, fall either side: the transient also depends on where
  // the branch's last release finds the pitch oscillation; measured 2.2 deg at 0, 4.9 at 20 ms,
  // 2.0 at 50 ms, 6.2 at 0.1 s and 5.4 at 0.2 s.)
  auto exitPeak = [](const Flown& f) {
    const double t1 = *f.result.cut->separation_s;
    return peakError_deg(f, 1, t1, t1 + 0.8);
  };
  const Flown lag0 = fly("paper_cut_45mm.yaml", {"contact_detection.lag_s=0"});
  const Flown lag1 = fly("paper_cut_45mm.yaml", {"contact_detection.lag_s=0.1"});
  const Flown lag2 = fly("paper_cut_45mm.yaml", {"contact_detection.lag_s=0.2"});
  for (const Flown* f : {&lag0, &lag1, &lag2}) ASSERT_TRUE(f->result.cut->separated());
  EXPECT_GT(exitPeak(lag1), 1.8 * exitPeak(lag0));
  EXPECT_GT(exitPeak(lag2), 1.8 * exitPeak(lag0));
}

TEST(CutScenarioTest, ABendingBranchIsCutAtTheAskedFeed) {
  // physics.branch_bending on (off by default, docs/reference.md): the paper's branch as a chain of
  // segments is still cut at 3 cm/s by the feed loop, within 15 % of D/u (it snaps first, so the cut
  // is shorter than D/u), and it differs from the rigid branch's run (the chain moves under the saw).
  const Flown bent = fly("paper_cut_45mm.yaml", {"physics.branch_bending=true"});
  const Flown rigid = fly("paper_cut_45mm.yaml");
  ASSERT_TRUE(bent.result.cut && rigid.result.cut);
  const cutting::CutStatus& c = cut(bent);
  ASSERT_TRUE(c.separated()) << "failure " << cutting::toString(c.failure);
  const double duration_s = *c.separation_s - *c.first_contact_s, D_over_u_s = c.diameter_m / 0.03;
  EXPECT_LT(duration_s, 1.15 * D_over_u_s);
  EXPECT_GT(duration_s, 0.6 * D_over_u_s);
  EXPECT_NE(c.peak_main_force_N, cut(rigid).peak_main_force_N);
}

TEST(CutScenarioTest, AnUprightBranchIsCutThroughInDOverU) {
  // No lean and a rigid branch, no bending moment: nothing snaps, the saw goes all the way,
  // T = D/u (docs/model.md section 8), within 10 % (the feed settles and the rim meets the bark a
  // little early). (A bending branch carries the robot's load on the part beyond through the kerf,
  // and snaps at 86 % even upright: docs/results.md.)
  const Flown f = fly("paper_cut_45mm.yaml", {"branch.lean_deg=0", "physics.branch_bending=false"});
  ASSERT_TRUE(f.result.cut);
  const cutting::CutStatus& c = cut(f);
  ASSERT_EQ(c.separation, cutting::Separation::CutThrough) << "failure " << cutting::toString(c.failure);
  const double expected_s = c.diameter_m / 0.03;
  EXPECT_NEAR(*c.separation_s - *c.first_contact_s, expected_s, 0.1 * expected_s);
}

TEST(CutScenarioTest, ABranchMeshFromTheScenarioIsCutLikeTheGeneratedOne) {
  // A user's branch mesh (base at the origin, axis +z), written here as an OBJ: a plain cylinder
  // 4 cm thick, 2.5 m long; it loads through assimp and the cut finds it by Bullet's contact.
  const auto dir = std::filesystem::temp_directory_path() / "skyprune_test_branch_mesh";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "my_branch.obj").string();
  skyprune::assets::writeObj(
      path, {skyprune::assets::frustumMesh("branch", Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2.5), 0.02, 0.02, 24)},
      "test branch");
  const Flown f = fly("paper_cut_45mm.yaml", {"branch.mesh=" + path, "branch.diameter_m=0.04", "branch.length_m=2.5",
                                              "branch.tip_diameter_m=0.04"});
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(f.result.cut);
  EXPECT_TRUE(cut(f).separated()) << "failure " << cutting::toString(cut(f).failure);
  EXPECT_NEAR(cut(f).diameter_m, 0.04, 1e-9);
}

TEST(CutScenarioTest, ThePaperCutPassesItsChecksAtBothEndsOfThePhysicsRateRange) {
  // physics.rate_hz accepts 500 Hz to 10 kHz: the cut at both ends is the 1 kHz cut within its
  // checks (success, attitude bounds, cut duration), and the cut's duration within 10 % of 1 kHz's.
  const Flown base = fly("paper_cut_45mm.yaml");
  ASSERT_TRUE(base.result.cut && base.result.cut->separated());
  const double base_s = *base.result.cut->separation_s - *base.result.cut->first_contact_s;
  for (const char* rate : {"500", "10000"}) {
    SCOPED_TRACE(std::string("physics.rate_hz = ") + rate);
    const Flown f = fly("paper_cut_45mm.yaml", {std::string("physics.rate_hz=") + rate});
    EXPECT_EQ(f.result.exit_status, ExitStatus::Completed);
    EXPECT_TRUE(f.result.checks_passed);
    ASSERT_TRUE(f.result.cut && f.result.cut->separated());
    EXPECT_NEAR(*f.result.cut->separation_s - *f.result.cut->first_contact_s, base_s, 0.1 * base_s);
  }
  // Outside the range: bad input.
  EXPECT_THROW(loadScenario(kRoot / "scenarios/paper_cut_45mm.yaml", {"physics.rate_hz=20000"}), ConfigError);
}

TEST(CutScenarioTest, TheTwinBladeCutsThePaperBranchAndItsBladesCancelEachOthersYaw) {
  // Two counter-rotating blades (assets/robots/pruner_twin_blade.yaml) on the paper's cut: both cut
  // into the branch, it comes off once for both, and their rim forces and motor reactions, opposite
  // in direction, cancel most of what one blade puts into yaw. Measured at 1 kHz: the largest yaw
  // error over the cut 0.054 deg against the single blade's 0.40; asserted with a factor 3 to spare.
  // (Over the whole run the largest comes after the separation, where the piece strikes the blade
  // of both: 0.21 against 0.97 deg, a figure set by where the piece happens to hit.)
  const Flown twin = fly("paper_cut_45mm_twin_blade.yaml");
  const Flown one = fly("paper_cut_45mm.yaml");
  ASSERT_EQ(twin.result.exit_status, ExitStatus::Completed) << twin.result.exit_reason;
  ASSERT_TRUE(twin.result.cut);
  const cutting::CutStatus& c = cut(twin);
  ASSERT_TRUE(c.separated()) << "failure " << cutting::toString(c.failure);
  ASSERT_EQ(twin.result.cut_blades.size(), 2u);
  for (const cutting::CutStatus& b : twin.result.cut_blades) {
    ASSERT_TRUE(b.first_contact_s);  // each blade cut into the wood
    EXPECT_LT(*b.first_contact_s, *c.separation_s - 1.0);
    ASSERT_TRUE(b.separation_s);
    EXPECT_EQ(*b.separation_s, *c.separation_s);  // one branch, one separation
    EXPECT_GT(b.peak_main_force_N, 1.0);
    EXPECT_EQ(b.failure, cutting::CutFailure::None);
  }
  EXPECT_TRUE(one.result.cut_blades.empty());  // one blade: the summary's section is its own
  // The contract's force column sums the blades' (the mission's columns after its five of the feed
  // loop's, four per blade: speed, depth, cutting force, contact); each blade cuts at its own
  // positive speed in its own spin.
  constexpr std::size_t b0 = 5, b1 = 9;
  bool cutting_seen = false;
  for (const TelemetryRow& r : twin.rows) {
    EXPECT_DOUBLE_EQ(r.cutting_force_N, r.mission[b0 + 2] + r.mission[b1 + 2]) << r.t_s;
    if (r.t_s > *c.first_contact_s + 0.2 && r.t_s < *c.separation_s - 0.2) {
      cutting_seen = true;
      EXPECT_GT(r.mission[b0], 500.0) << r.t_s;  // blade 0 rad/s
      EXPECT_GT(r.mission[b1], 500.0) << r.t_s;  // blade 1 rad/s
      EXPECT_GT(r.mission[b0 + 1], 0.0) << r.t_s;  // both in the wood
      EXPECT_GT(r.mission[b1 + 1], 0.0) << r.t_s;
    }
  }
  EXPECT_TRUE(cutting_seen);
  const double twin_yaw_cut = twin.result.cutting_attitude->max_abs_yaw_error_deg;
  const double one_yaw_cut = one.result.cutting_attitude->max_abs_yaw_error_deg;
  EXPECT_LT(twin_yaw_cut, 0.33 * one_yaw_cut) << twin_yaw_cut << " vs " << one_yaw_cut;
}
