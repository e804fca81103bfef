// Clearing a corridor's pure pieces: the tree generator (determinism, Leonardo's rule), the
// intrusion of a branch into a line's clearance against hand-computed cases, the cut point's
// rules, the outside-in order and the fall path.
#include "sim/config_io.h"
#include "sim/corridor_plan.h"
#include "sim/job_scene.h"
#include "sim/missions/clear_corridor.h"
#include "sim/tree_generator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

using namespace skyprune::sim;
using Eigen::Vector3d;

namespace {
/// Bisection ends at 1e-10 m; golden section at ~1e-12 of the length: 1e-8 m is well above both.
constexpr double kTol_m = 1e-8;

/// An upright branch of constant diameter d at the origin, 9 m long, under a line along x 10 m up.
BranchAxis upright(double d_m) { return {Vector3d(0, 0, 0), Vector3d(0, 0, 9), d_m, d_m}; }
const std::vector<Vector3d> kLineAbove{{-20, 0, 10}, {20, 0, 10}};

const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;
Scenario parse(const std::string& body, const std::vector<std::string>& sets = {}) {
  return parseScenario("robot: " + (kRoot / "assets/robots/pruner.yaml").string() + "\n" + body, "inline.yaml",
                       kRoot / "scenarios", sets);
}
std::string errorOf(const std::string& body, const std::vector<std::string>& sets = {}) {
  try {
    parse(body, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
const std::string kCorridor = R"(
mission: {type: clear_corridor, battery_swaps: 1}
cutting: {species_file: ../assets/wood_species.yaml}
power_line: {points_m: [[-5, 1.5, 9], [5, 1.5, 9]], clearance_m: 0.5}
corridor: {clearance_m: 2.8}
)";
}  // namespace

TEST(TreeGeneratorTest, SameSeedSameBitsOtherSeedOtherTree) {
  TreeGeneratorConfig g;
  g.branches = 12;
  g.seed = 7;
  const auto a = generateBranches(g), b = generateBranches(g);
  ASSERT_EQ(a.size(), 12u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].diameter_m, b[i].diameter_m);
    EXPECT_EQ(a[i].height_m, b[i].height_m);
    EXPECT_EQ(a[i].azimuth_deg, b[i].azimuth_deg);
    EXPECT_EQ(a[i].lean_deg, b[i].lean_deg);
  }
  g.seed = 8;
  EXPECT_NE(generateBranches(g)[0].azimuth_deg, a[0].azimuth_deg);
}

TEST(TreeGeneratorTest, LeonardoRuleAndRanges) {
  TreeGeneratorConfig g;
  g.branches = 9;
  g.trunk_diameter_m = 0.12;
  g.diameter_spread = 0.3;
  g.height_range_m = {2.0, 5.0};
  g.azimuths_deg = {10.0, 170.0};
  g.elevations_deg = {60.0, 80.0};
  const auto br = generateBranches(g);
  double sum_d2 = 0.0, lo = 1e9, hi = 0.0;
  for (std::size_t i = 0; i < br.size(); ++i) {
    sum_d2 += br[i].diameter_m * br[i].diameter_m;
    lo = std::min(lo, br[i].diameter_m);
    hi = std::max(hi, br[i].diameter_m);
    // Stratified heights: branch i in the i-th of 9 equal bands.
    const double band = static_cast<double>(i);
    EXPECT_GE(br[i].height_m, 2.0 + band * 3.0 / 9.0);
    EXPECT_LE(br[i].height_m, 2.0 + (band + 1.0) * 3.0 / 9.0);
    EXPECT_GE(br[i].azimuth_deg, 10.0);
    EXPECT_LE(br[i].azimuth_deg, 170.0);
    EXPECT_GE(br[i].lean_deg, -30.0);  // elevation 60..80: leaning 10..30 deg away from the trunk
    EXPECT_LE(br[i].lean_deg, -10.0);
  }
  // Sum of the branches' sections is the trunk's (to rounding: 1e-12 relative).
  EXPECT_NEAR(sum_d2, 0.12 * 0.12, 1e-12 * 0.12 * 0.12);
  // The spread bounds the ratio of two diameters: (1 + s) / (1 - s).
  EXPECT_LE(hi / lo, 1.3 / 0.7 + 1e-12);
  g.height_range_m = {5.0, 2.0};
  EXPECT_THROW(validateGenerator(g), std::invalid_argument);
  g.height_range_m = {2.0, 9.0};
  g.trunk_height_m = 8.0;
  EXPECT_THROW(validateGenerator(g), std::invalid_argument);
}

TEST(CorridorIntrusionTest, UprightBranchUnderALine) {
  // Axis point at height s is 10 - s from the line: inside a 2 m clearance from s = 8 to the tip.
  const Intrusion thin = intrusion(upright(0.0), kLineAbove, 2.0);
  ASSERT_TRUE(thin.intrudes);
  EXPECT_NEAR(thin.enter_m, 8.0, kTol_m);
  EXPECT_NEAR(thin.exit_m, 9.0, kTol_m);
  EXPECT_NEAR(thin.inside_m, 1.0, kTol_m);
  EXPECT_NEAR(thin.deepest_m, 9.0, kTol_m);
  EXPECT_NEAR(thin.min_gap_m, 1.0, kTol_m);
  // 0.2 m thick: the surface is 0.1 m nearer, so it enters 0.1 m lower.
  const Intrusion thick = intrusion(upright(0.2), kLineAbove, 2.0);
  EXPECT_NEAR(thick.enter_m, 7.9, kTol_m);
  EXPECT_NEAR(thick.min_gap_m, 0.9, kTol_m);
  EXPECT_FALSE(intrusion(upright(0.0), kLineAbove, 0.99).intrudes);
}

TEST(CorridorIntrusionTest, TwoSpansAndAParallelBranch) {
  // A horizontal branch along x at y = 1.5 beside a line along x: every point 1.5 m away.
  const BranchAxis along{Vector3d(0, 1.5, 10), Vector3d(3, 1.5, 10), 0.0, 0.0};
  const Intrusion all = intrusion(along, kLineAbove, 2.0);
  ASSERT_TRUE(all.intrudes);
  EXPECT_NEAR(all.enter_m, 0.0, kTol_m);
  EXPECT_NEAR(all.inside_m, 3.0, kTol_m);
  // Two spans meeting at (0, 0, 10) at a right angle; a branch along y = x passes the corner at
  // distance 0 and each span's clearance of 1 m holds it for sqrt(2) m on either side of the corner.
  const std::vector<Vector3d> corner{{10, 0, 10}, {0, 0, 10}, {0, 10, 10}};
  const BranchAxis diag{Vector3d(-3, -3, 10), Vector3d(3, 3, 10), 0.0, 0.0};
  const Intrusion in = intrusion(diag, corner, 1.0);
  ASSERT_TRUE(in.intrudes);
  // Near the corner the closest span point is the corner itself for the part with x, y < 0: the
  // distance is |p|, inside for |p| < 1, i.e. from s = 3 sqrt(2) - 1; beyond the corner each span is
  // at distance x (or y) = s' / sqrt(2): inside to s' = sqrt(2).
  EXPECT_NEAR(in.enter_m, 3.0 * std::sqrt(2.0) - 1.0, kTol_m);
  EXPECT_NEAR(in.exit_m, 3.0 * std::sqrt(2.0) + std::sqrt(2.0), kTol_m);
}

TEST(CorridorCutTest, OutsideTheMarginAStubFromTheParentWithinTheSaw) {
  CutRules rules;
  rules.clearance_m = 2.0;
  rules.margin_m = 0.5;
  rules.stub_m = 0.1;
  rules.saw.depth_m = 0.047;
  rules.saw.power_diameter_m = 0.042;
  // The surface 2.5 m from the line at s = 7.5: the cut there.
  CutChoice c = chooseCut(upright(0.03), kLineAbove, rules);
  EXPECT_TRUE(c.ok) << c.reason;
  EXPECT_NEAR(c.along_m, 7.5 - 0.015, kTol_m);
  EXPECT_NEAR(surfaceGap_m(upright(0.03), kLineAbove, c.along_m), 2.5, kTol_m);
  rules.stub_m = 8.0;
  EXPECT_EQ(chooseCut(upright(0.03), kLineAbove, rules).reason, "within_stub");
  rules.stub_m = 0.1;
  EXPECT_EQ(chooseCut(upright(0.05), kLineAbove, rules).reason, "beyond_saw_depth");
  EXPECT_EQ(chooseCut(upright(0.045), kLineAbove, rules).reason, "beyond_saw_power");
  // Its base already within the margin: only a cut at the parent would clear it.
  const BranchAxis high{Vector3d(0, 0, 8), Vector3d(0, 0, 9), 0.02, 0.02};
  EXPECT_EQ(chooseCut(high, kLineAbove, rules).reason, "corridor_at_parent");
}

TEST(CorridorOrderTest, OutsideInThenTopDown) {
  const std::vector<Vector3d> p{{1, 0, 5}, {0, 3, 2}, {-2, 0, 4}, {0, -2, 6}};
  const std::vector<int> order = outsideInOrder(p, Eigen::Vector2d::Zero());
  ASSERT_EQ(order.size(), 4u);
  EXPECT_EQ(order[0], 1);  // 3 m out
  EXPECT_EQ(order[1], 3);  // 2 m out, 6 m up
  EXPECT_EQ(order[2], 2);  // 2 m out, 4 m up
  EXPECT_EQ(order[3], 0);
}

TEST(CorridorFallTest, ClearWhenTheLineIsAboveThroughWhenBelow) {
  // A horizontal branch 5 m up, cut at its middle: the piece [1, 2] m of constant thickness has its
  // centre of mass at 1.5 m and sweeps a sphere of 0.5 m (its half-length) plus its radius, 0.01 m.
  const BranchAxis b{Vector3d(0, 0, 5), Vector3d(2, 0, 5), 0.02, 0.02};
  const FallPath above = fallPath(b, 1.0, {{1.5, -5, 10}, {1.5, 5, 10}}, 0.0);
  EXPECT_NEAR(above.com_W_m.x(), 1.5, 1e-12);
  EXPECT_NEAR(above.sweep_radius_m, 0.51, 1e-12);
  EXPECT_NEAR(above.line_gap_m, 5.0 - 0.51, 1e-12);
  const FallPath below = fallPath(b, 1.0, {{1.5, -5, 2}, {1.5, 5, 2}}, 0.0);
  EXPECT_NEAR(below.line_gap_m, -0.51, 1e-12);  // the drop crosses the conductor
  // Beside the drop, 3 m off in y at 2 m up.
  const FallPath beside = fallPath(b, 1.0, {{-5, 3, 2}, {5, 3, 2}}, 0.0);
  EXPECT_NEAR(beside.line_gap_m, 3.0 - 0.51, 1e-12);
}

TEST(CorridorKeysTest, BadInputNamesFileAndKey) {
  const std::string gen = "tree: {generator: {branches: 6, trunk_height_m: 9.0}}\n";
  EXPECT_EQ(errorOf(kCorridor + gen), "");
  std::string e = errorOf(kCorridor + gen, {"tree.generator.height_range_m=[5, 2]"});
  EXPECT_NE(e.find("inline.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("tree.generator.height_range_m"), std::string::npos) << e;
  e = errorOf(kCorridor + gen, {"tree.generator.elevations_deg=[30, 80]"});
  EXPECT_NE(e.find("tree.generator.elevations_deg"), std::string::npos) << e;
  e = errorOf(kCorridor + gen, {"corridor.clearance_m=0.3"});
  EXPECT_NE(e.find("corridor.clearance_m"), std::string::npos) << e;
  e = errorOf(kCorridor + gen, {"mission.swap_time_s=-1"});
  EXPECT_NE(e.find("mission.swap_time_s"), std::string::npos) << e;
  e = errorOf(kCorridor);  // neither generated nor listed branches
  EXPECT_NE(e.find("tree.generator.branches"), std::string::npos) << e;
  e = errorOf("mission: {type: hover}\n" + gen);
  EXPECT_NE(e.find("only read with mission.type pruning_job or clear_corridor"), std::string::npos) << e;
}

TEST(CorridorKeysTest, APruningJobTakesGeneratedBranchesAfterItsListedOnes) {
  const std::string job = R"(
mission: {type: pruning_job}
cutting: {species_file: ../assets/wood_species.yaml}
power_line: {points_m: [[-5, 3, 9], [5, 3, 9]], clearance_m: 1.0}
)";
  const Scenario s = parse(job + "tree:\n  branches: [{diameter_m: 0.03}]\n  generator: {branches: 4, trunk_height_m: 9.0}\n");
  const Scenario j = withGeneratedBranches(s);
  ASSERT_EQ(j.tree.branches.size(), 5u);
  EXPECT_EQ(j.tree.generator.branches, 0);
  EXPECT_DOUBLE_EQ(j.tree.branches[0].diameter_m, 0.03);
  const std::vector<GeneratedBranch> g = generateBranches(s.tree.generator);
  for (std::size_t i = 0; i < g.size(); ++i) {
    EXPECT_DOUBLE_EQ(j.tree.branches[i + 1].diameter_m, g[i].diameter_m) << i;
    EXPECT_DOUBLE_EQ(j.tree.branches[i + 1].height_m, g[i].height_m) << i;
  }
  // Neither listed nor generated branches: the job names both keys.
  const std::string e = errorOf(job);
  EXPECT_NE(e.find("tree.generator.branches"), std::string::npos) << e;
}

TEST(CorridorKeysTest, GeneratedBranchesFollowTheListedOnes) {
  const Scenario s = parse(kCorridor + R"(
tree:
  trunk_diameter_m: 0.3
  branches: [{diameter_m: 0.02, azimuth_deg: 90, height_m: 3.0}]
  generator: {branches: 5, trunk_diameter_m: 0.1, trunk_height_m: 9.0, seed: 4}
)");
  const Scenario j = corridorJobScenario(s);
  ASSERT_EQ(j.tree.branches.size(), 6u);
  EXPECT_EQ(j.tree.branches[0].diameter_m, 0.02);
  EXPECT_EQ(j.tree.trunk_diameter_m, 0.1);  // the generator's trunk
  const auto gen = generateBranches(s.tree.generator);
  for (std::size_t i = 0; i < gen.size(); ++i) {
    EXPECT_EQ(j.tree.branches[i + 1].diameter_m, gen[i].diameter_m);
    EXPECT_EQ(j.tree.branches[i + 1].height_m, gen[i].height_m);
  }
}

TEST(CorridorFallTest, CutShorterFirstWhenTheWholePieceWouldFallThroughTheClearance) {
  // An upright 4 m branch of constant 2 cm, cut at 1 m, beside a line along x 1.5 m off in y and 2 m
  // up: the 3 m piece sweeps 1.51 m about its drop and reaches 0.01 m past the line, inside a 0.5 m
  // clearance. Two pieces of about 1.5 m each sweep about 0.76 m: 0.74 m from the line, clear.
  const BranchAxis b{Vector3d(0, 0, 0), Vector3d(0, 0, 4), 0.02, 0.02};
  const std::vector<Vector3d> line{{-5, 1.5, 2}, {5, 1.5, 2}};
  EXPECT_NEAR(fallPath(b, 1.0, line, 0.0).line_gap_m, 1.5 - 1.51, 1e-12);
  const TwoCuts two = planTwoCuts(b, 1.0, line, 0.0, 0.5);
  ASSERT_TRUE(two.ok);
  // The best split halves the 3 m (both pieces then sweep the same sphere), to the 2 cm step.
  EXPECT_NEAR(two.outer_along_m, 2.5, 0.02 + 1e-9);
  EXPECT_GE(two.outer_fall.line_gap_m, 0.5);
  EXPECT_GE(two.inner_fall.line_gap_m, 0.5);
  EXPECT_NEAR(two.inner_fall.sweep_radius_m, (two.outer_along_m - 1.0) / 2.0 + 0.01, 1e-9);
  // A line over the drop: no split keeps the pieces out of its clearance.
  EXPECT_FALSE(planTwoCuts(b, 1.0, {{-5, 0, 2}, {5, 0, 2}}, 0.0, 0.5).ok);
}
