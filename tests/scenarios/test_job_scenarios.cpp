// Pruning jobs on the shipped scenarios (label: scenario): every target cut in one world, the robot
// clear of the line's clearance by its collision shape, a piece that falls into the clearance
// reported with its time, and the battery ending the job.
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

using namespace skyprune::sim;

namespace {
const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;

RunResult fly(const std::string& scenario, const std::vector<std::string>& sets = {}) {
  return runScenario(loadScenario(kRoot / "scenarios" / scenario, sets));
}
}  // namespace

TEST(JobScenarioTest, ThreeBranchesAllCutClearOfTheLine) {
  const RunResult r = fly("job_three_branches.yaml");
  ASSERT_EQ(r.exit_status, ExitStatus::Completed) << r.exit_reason;
  ASSERT_TRUE(r.job);
  const JobReport& j = *r.job;
  ASSERT_EQ(j.targets.size(), 3u);
  double previous_end_s = 0.0;
  for (const TargetReport& t : j.targets) {
    ASSERT_TRUE(t.cut && t.cut->separated()) << "branch " << t.branch;
    // One after another: each starts after the last one ended.
    ASSERT_TRUE(t.transit_start_s && t.end_s);
    EXPECT_GE(*t.transit_start_s, previous_end_s - 1e-9);
    previous_end_s = *t.end_s;
    // The cut takes at most 1.1 D/u (a snap ends it sooner) and holds the attitude within 2 deg.
    const double duration_s = *t.cut->separation_s - *t.cut->first_contact_s;
    EXPECT_LE(duration_s, 1.1 * t.cut->diameter_m / 0.03) << "branch " << t.branch;
    EXPECT_LT(t.cutting_attitude.max_abs_roll_deg, 2.0);
    EXPECT_LT(t.cutting_attitude.max_abs_pitch_deg, 2.0);
    // The piece fell to the ground (its CoM within a few branch radii of it), far from the line.
    ASSERT_TRUE(t.piece_final_W_m);
    EXPECT_LT(t.piece_final_W_m->z(), 0.1);
    EXPECT_FALSE(t.piece_hit_line_s);
  }
  // The airframe never touched the tree (trunk, limbs, branches, stumps); a falling piece it may
  // touch is reported on its own, not as the tree.
  EXPECT_FALSE(j.tree_contact_s) << "at " << j.tree_contact_s.value_or(-1.0) << " s";
  EXPECT_EQ(j.tree_contact_samples, 0);
  // The robot's shape never came within the clearance (1 m) of the line, 3 m from the trunk.
  ASSERT_TRUE(j.min_line_distance_m);
  EXPECT_GT(*j.min_line_distance_m, 1.0);
  // Energy: hover alone draws ~1.3 kW (4 k_m w^3 / 0.8 at w = 404 rad/s); the job is near that.
  ASSERT_TRUE(j.finished_s);
  const double hover_Wh = 4.0 * 4.0e-6 * std::pow(404.0, 3) / 0.8 * *j.finished_s / 3600.0;
  EXPECT_NEAR(j.energy_Wh, hover_Wh, 0.15 * hover_Wh);
  EXPECT_TRUE(r.checks_passed);
  // The battery check's estimate for the last target and the way home: above what they took, and
  // not so far above that it throws capacity away.
  const TargetReport& last = j.targets.back();
  double return_Wh = 0.0;
  for (const auto& [phase, e_Wh] : j.energy_by_phase_Wh) return_Wh += phase == "return" ? e_Wh : 0.0;
  const double took_Wh = last.energy_Wh + return_Wh;
  EXPECT_GT(last.estimate_Wh, took_Wh);
  EXPECT_LT(last.estimate_Wh, 1.6 * took_Wh);
}

TEST(JobScenarioTest, TheTwinBladeCutsEveryTargetWithBothBladesAndLessYaw) {
  // job_three_branches flown with the twin blade: each target cut with both blades (each into the
  // wood before the branch comes off, one separation for both), the per-blade results beside each
  // target's, and what the single cut shows (paper_cut_45mm_twin_blade) on every target: the
  // blades' opposite rim forces and motor reactions cancel most of the yaw the single blade puts
  // in. Measured at 1 kHz: the largest yaw error over each cut 0.04, 0.08 and 0.22 deg against
  // 0.28, 0.29 and 0.60 (asserted at half); the job's energy 35.9 Wh against 33.8 (+6 %: the
  // second motor and the feed thrust against two kerfs), asserted within 15 %.
  const RunResult twin = fly("job_twin_blade.yaml");
  const RunResult one = fly("job_three_branches.yaml");
  ASSERT_EQ(twin.exit_status, ExitStatus::Completed) << twin.exit_reason;
  ASSERT_TRUE(twin.job && one.job);
  ASSERT_EQ(twin.job->targets.size(), 3u);
  ASSERT_EQ(one.job->targets.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const TargetReport& t = twin.job->targets[i];
    const TargetReport& o = one.job->targets[i];
    ASSERT_EQ(t.branch, o.branch);
    ASSERT_TRUE(t.cut && t.cut->separated()) << "branch " << t.branch;
    ASSERT_EQ(t.cut_blades.size(), 2u) << "branch " << t.branch;
    EXPECT_TRUE(o.cut_blades.empty());  // one blade: the target's own entries are its
    for (const skyprune::cutting::CutStatus& b : t.cut_blades) {
      ASSERT_TRUE(b.first_contact_s && b.separation_s) << "branch " << t.branch;
      EXPECT_LT(*b.first_contact_s, *t.cut->separation_s - 0.3) << "branch " << t.branch;
      EXPECT_EQ(*b.separation_s, *t.cut->separation_s);
      EXPECT_GT(b.peak_main_force_N, 1.0);
      EXPECT_EQ(b.failure, skyprune::cutting::CutFailure::None);
    }
    // The target's force is the blades' summed: its peak above either blade's.
    EXPECT_GT(t.cut->peak_main_force_N, std::max(t.cut_blades[0].peak_main_force_N, t.cut_blades[1].peak_main_force_N));
    EXPECT_LT(t.cutting_attitude.max_abs_yaw_error_deg, 0.5 * o.cutting_attitude.max_abs_yaw_error_deg)
        << "branch " << t.branch;
    EXPECT_LT(t.cutting_attitude.max_abs_roll_deg, 2.0);
    EXPECT_LT(t.cutting_attitude.max_abs_pitch_deg, 2.0);
    ASSERT_TRUE(t.piece_final_W_m);
    EXPECT_FALSE(t.piece_hit_line_s);
  }
  EXPECT_GT(twin.job->energy_Wh, one.job->energy_Wh);
  EXPECT_LT(twin.job->energy_Wh, 1.15 * one.job->energy_Wh);
  ASSERT_TRUE(twin.job->min_line_distance_m);
  EXPECT_GT(*twin.job->min_line_distance_m, 1.0);
  EXPECT_TRUE(twin.checks_passed);
}

TEST(JobScenarioTest, TheBatteryCheckSkipsWhatTheReserveCannotCoverAndFliesHome) {
  // 35 Wh, 15 % kept: after two branches (18 Wh) the third and the way home are estimated at 21 Wh,
  // more than the 11.7 Wh left above the reserve.
  const RunResult r = fly("job_battery_reserve.yaml");
  ASSERT_EQ(r.exit_status, ExitStatus::Completed) << r.exit_reason;
  ASSERT_TRUE(r.job);
  const JobReport& j = *r.job;
  ASSERT_EQ(j.targets.size(), 3u);
  EXPECT_TRUE(j.targets[0].cut && j.targets[0].cut->separated());
  EXPECT_TRUE(j.targets[1].cut && j.targets[1].cut->separated());
  EXPECT_TRUE(j.targets[2].battery_reserve);
  EXPECT_FALSE(j.targets[2].arrive_s) << "never flown to";
  ASSERT_TRUE(j.finished_s) << "home again";
  EXPECT_LT(j.energy_Wh, 0.85 * 35.0);
  EXPECT_TRUE(r.checks_passed);
  // Without the check the job takes the third branch too and lands with its reserve spent (33 of
  // 35 Wh): the check gave up a branch to keep the reserve.
  const RunResult unchecked = fly("job_battery_reserve.yaml", {"mission.battery_reserve_fraction=-1"});
  ASSERT_TRUE(unchecked.job);
  EXPECT_EQ(unchecked.exit_status, ExitStatus::Completed);
  EXPECT_GT(unchecked.job->energy_Wh, 0.85 * 35.0);
}

TEST(JobScenarioTest, PieceOverTheLineEntersItsClearance) {
  const RunResult r = fly("job_piece_onto_line.yaml");
  ASSERT_TRUE(r.job);
  ASSERT_EQ(r.job->targets.size(), 1u);
  const TargetReport& t = r.job->targets[0];
  ASSERT_TRUE(t.cut && t.cut->separated());
  ASSERT_TRUE(t.piece_hit_line_s);
  // It enters the clearance after the separation, within the fall from 1.4 m above the line (0.6 s).
  EXPECT_GT(*t.piece_hit_line_s, *t.cut->separation_s);
  EXPECT_LT(*t.piece_hit_line_s, *t.cut->separation_s + 1.5);
  // The robot itself stayed out of the clearance.
  EXPECT_GT(*r.job->min_line_distance_m, 0.5);
  EXPECT_TRUE(r.checks_passed);  // the scenario expects pieces_clear_of_line: false
}

TEST(JobScenarioTest, BatteryEndsTheJob) {
  const RunResult r = fly("job_battery.yaml");
  EXPECT_EQ(r.exit_status, ExitStatus::BatteryEmpty);
  ASSERT_TRUE(r.job);
  EXPECT_NEAR(r.job->energy_Wh, 20.0, 0.01);
  EXPECT_FALSE(r.job->finished_s);
  EXPECT_TRUE(r.checks_passed);
}

TEST(JobScenarioTest, SetReachesABranchByIndex) {
  // A thicker branch by --set on its index: the cut takes longer.
  const RunResult thin = fly("job_piece_onto_line.yaml");
  const RunResult thick = fly("job_piece_onto_line.yaml", {"tree.branches.0.diameter_m=0.045"});
  ASSERT_TRUE(thin.job && thick.job);
  EXPECT_GT(thick.job->targets[0].cut->diameter_m, thin.job->targets[0].cut->diameter_m);
  EXPECT_GT(*thick.job->targets[0].cut->separation_s - *thick.job->targets[0].cut->first_contact_s,
            *thin.job->targets[0].cut->separation_s - *thin.job->targets[0].cut->first_contact_s);
}

namespace {
/// A pruning job of `branches` 3 cm branches crowded into 10 deg of azimuth and 1 cm of height (each
/// overlapping its neighbours), and a power line 3 m north of the trunk as `line_points` points on
/// one straight line, flown for `duration_s`.
std::string crowdedJob(int branches, int line_points, double duration_s) {
  std::string y = "name: crowded\nduration_s: " + std::to_string(duration_s) + "\nseed: 1\nrobot: " +
                  (kRoot / "assets/robots/pruner.yaml").string() + "\ntree:\n  branches:\n";
  for (int i = 0; i < branches; ++i) {
    y += "    - {diameter_m: 0.03, height_m: " + std::to_string(2.0 + 0.001 * (i % 10)) +
         ", azimuth_deg: " + std::to_string(0.01 * i) + "}\n";
  }
  y += "power_line:\n  clearance_m: 1.0\n  points_m:\n";
  for (int k = 0; k < line_points; ++k) {
    y += "    - [" + std::to_string(-15.0 + 30.0 * k / (line_points - 1)) + ", 3.0, 5.0]\n";
  }
  y += "cutting: {species_file: " + (kRoot / "assets/wood_species.yaml").string() +
       "}\ninitial:\n  position_m: [0.0, -5.0, 2.5]\nmission:\n  type: pruning_job\n";
  return y;
}
}  // namespace

TEST(JobScenarioTest, TwoHundredOverlappingBranchesAndAFiveThousandPointLineFlyAsOneBranchAndTwoPoints) {
  // 200 branches that overlap one another (held to the tree where they touch, they are no pair:
  // physics/world.h) and a line of 5000 points (4999 spans, most of them passed over by their
  // bounds): the robot flies towards the first target as it does with that branch alone on a
  // two-point line, and its closest approach to the line is the same to GJK's tolerance.
  const double duration_s = 0.2;
  const RunResult crowded = runScenario(parseScenario(crowdedJob(200, 5000, duration_s), "crowded.yaml", kRoot));
  const RunResult alone = runScenario(parseScenario(crowdedJob(1, 2, duration_s), "alone.yaml", kRoot));
  ASSERT_EQ(crowded.exit_status, ExitStatus::Completed) << crowded.exit_reason;
  ASSERT_EQ(alone.exit_status, ExitStatus::Completed) << alone.exit_reason;
  ASSERT_TRUE(crowded.job && alone.job);
  ASSERT_EQ(crowded.job->targets.size(), 200u);
  const TargetReport& first = crowded.job->targets.front();
  EXPECT_EQ(first.branch, 0);
  ASSERT_TRUE(first.transit_start_s);
  EXPECT_EQ(*first.transit_start_s, 0.0);
  EXPECT_GT(first.route_length_m, 1.0);
  EXPECT_FALSE(crowded.job->tree_contact_s);
  ASSERT_TRUE(crowded.job->min_line_distance_m && alone.job->min_line_distance_m);
  EXPECT_NEAR(*crowded.job->min_line_distance_m, *alone.job->min_line_distance_m, 1e-6);
  // The attitude over the flight as with the one branch (the transit differs only where the route
  // round the crowd does), within 0.05 deg.
  EXPECT_NEAR(crowded.attitude.max_abs_roll_deg, alone.attitude.max_abs_roll_deg, 0.05);
  EXPECT_NEAR(crowded.attitude.max_abs_pitch_deg, alone.attitude.max_abs_pitch_deg, 0.05);
}
