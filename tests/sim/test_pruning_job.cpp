// Pruning jobs' pure pieces: segment and line distances against closed forms, transit routes clear
// of the tree and the line, energy integration; and the scenario keys (tree.branches, power_line,
// --set by list index).
#include "sim/config_io.h"
#include "sim/energy.h"
#include "sim/job_route.h"
#include "sim/job_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

using namespace skyprune::sim;
using Eigen::Vector3d;

namespace {
const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;
constexpr double kTol_m = 1e-12;

std::string errorOf(const std::string& body, const std::vector<std::string>& sets = {}) {
  try {
    parseScenario("robot: " + (kRoot / "assets/robots/pruner.yaml").string() + "\n" + body, "inline.yaml",
                  kRoot / "scenarios", sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const char* kJob = R"(
mission: {type: pruning_job}
cutting: {species_file: ../assets/wood_species.yaml}
tree:
  branches:
    - {diameter_m: 0.03, azimuth_deg: 0.0}
    - {diameter_m: 0.04, azimuth_deg: 180.0, height_m: 2.5}
power_line: {points_m: [[-5, 3, 4], [5, 3, 4]], clearance_m: 1.0}
)";
}  // namespace

TEST(SegmentDistanceTest, ClosedForms) {
  // Skew perpendicular lines 2 apart, crossing in projection at their middles.
  EXPECT_NEAR(segmentDistance_m({-1, 0, 0}, {1, 0, 0}, {0, -1, 2}, {0, 1, 2}), 2.0, kTol_m);
  // Parallel, overlapping: the gap between the lines.
  EXPECT_NEAR(segmentDistance_m({0, 0, 0}, {2, 0, 0}, {1, 0.5, 0}, {3, 0.5, 0}), 0.5, kTol_m);
  // Collinear, apart: end to end.
  EXPECT_NEAR(segmentDistance_m({0, 0, 0}, {1, 0, 0}, {3, 0, 0}, {4, 0, 0}), 2.0, kTol_m);
  // Crossing: zero.
  EXPECT_NEAR(segmentDistance_m({-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}), 0.0, kTol_m);
  // A point (degenerate segment) against a segment: to the end beyond the projection.
  EXPECT_NEAR(segmentDistance_m({3, 4, 0}, {3, 4, 0}, {-1, 0, 0}, {0, 0, 0}), 5.0, kTol_m);
  EXPECT_NEAR(pointSegmentDistance_m({0.5, 1, 0}, {0, 0, 0}, {1, 0, 0}), 1.0, kTol_m);
  EXPECT_EQ(polylineDistance_m({0, 0, 0}, {1, 0, 0}, {{0, 0, 1}}), std::numeric_limits<double>::infinity());
}

TEST(SegmentDistanceTest, NeverAboveAnySampledPairAndAttainedBySome) {
  // Seeded property sweep: the closest distance is <= every sampled pair and within the sampling
  // step of the best one.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d a0(u(rng), u(rng), u(rng)), a1(u(rng), u(rng), u(rng)), b0(u(rng), u(rng), u(rng)),
        b1(u(rng), u(rng), u(rng));
    const double d = segmentDistance_m(a0, a1, b0, b1);
    double sampled = 1e9;
    constexpr int kN = 200;
    for (int i = 0; i <= kN; ++i) {
      for (int j = 0; j <= kN; ++j) {
        sampled = std::min(sampled, ((a0 + (a1 - a0) * i / kN) - (b0 + (b1 - b0) * j / kN)).norm());
      }
    }
    const double step = ((a1 - a0).norm() + (b1 - b0).norm()) / kN;
    EXPECT_LE(d, sampled + 1e-12) << "trial " << trial;
    EXPECT_GE(d, sampled - step) << "trial " << trial;
  }
}

TEST(RouteTest, GoesTheOtherWayRoundWhenTheLineBlocksTheShortArc) {
  RouteWorld w;
  w.ring_radius_m = 2.0;
  // A line running north of the tree, its clearance reaching past the ring's north side.
  const double keep_m = 1.5;
  w.obstacles.push_back({{-10, 2.5, 3}, {10, 2.5, 3}, 0.0, keep_m, -1});
  const Vector3d from(2.5, 0, 3), to(-2.5, 0, 3);  // east to west: via north (blocked) or south
  const Route r = planRoute(w, from, to, -1, -1);
  ASSERT_TRUE(r.clear);
  for (std::size_t i = 1; i < r.points_W_m.size(); ++i) {
    EXPECT_GE(segmentDistance_m(r.points_W_m[i - 1], r.points_W_m[i], w.obstacles[0].a_W_m, w.obstacles[0].b_W_m),
              keep_m - 1e-9)
        << "leg " << i;
    EXPECT_LT(r.points_W_m[i].y(), 1.0) << "the route went north, under the line";
  }
  // Half the ring plus the two radial legs, as chords (shorter than the arc by under 1 %).
  EXPECT_NEAR(r.length_m, M_PI * 2.0 + 2.0 * 0.5, 0.01 * M_PI * 2.0);
}

TEST(RouteTest, ClimbsOverWhenBothWaysAreBlockedAtTheEndsHeight) {
  RouteWorld w;
  w.ring_radius_m = 2.0;
  w.altitude_step_m = 1.0;
  // A low line crossing the whole tree east-west at the ends' height: only a climb clears it.
  w.obstacles.push_back({{-10, 0, 3}, {10, 0, 3}, 0.0, 1.2, -1});
  const Route r = planRoute(w, {0, -3.5, 3}, {0, 3.5, 3}, -1, -1);
  ASSERT_TRUE(r.clear);
  double top = 0.0;
  for (const Vector3d& p : r.points_W_m) top = std::max(top, p.z());
  EXPECT_GE(top, 3.0 + 1.2);
}

TEST(RouteTest, NoRouteWhenTheEndIsInsideTheClearance) {
  RouteWorld w;
  w.obstacles.push_back({{-10, 0, 3}, {10, 0, 3}, 0.0, 1.0, -1});
  EXPECT_FALSE(planRoute(w, {0, -5, 3}, {0, 0.5, 3.5}, -1, -1).clear);  // 0.71 m from it
}

TEST(RouteTest, TrapezoidEndsAtRestAtTheEnd) {
  const double L = 3.0, v = 0.5, a = 0.2;
  EXPECT_DOUBLE_EQ(trapezoid(L, v, a, 0.0).first, 0.0);
  const double t_total = L / v + v / a;  // cruise time plus one ramp
  EXPECT_NEAR(trapezoid(L, v, a, t_total).first, L, 1e-9);
  EXPECT_NEAR(trapezoid(L, v, a, t_total).second, 0.0, 1e-9);
  EXPECT_NEAR(trapezoid(L, v, a, t_total / 2.0).second, v, 1e-12);
  // Too short to reach the cruise speed: a triangle peaking at sqrt(a L).
  EXPECT_NEAR(trapezoid(0.1, v, a, std::sqrt(0.1 / a)).second, std::sqrt(a * 0.1), 1e-12);
}

TEST(EnergyTest, RotorShaftPowerIsKmOmegaCubedThroughTheEfficiency) {
  PowerModel m;
  m.avionics_W = 0.0;
  m.duct_W_per_N = 0.0;
  const double w = 400.0;
  const PowerDraw p = electricalPower(m, Eigen::Vector4d::Constant(w), 0.0, 0.0, 0.0, 0.0, 0.0);
  EXPECT_NEAR(p.rotors_W, 4.0 * m.k_m_Nms2[0] * w * w * w / m.efficiency, 1e-9);
  const PowerDraw saw = electricalPower(m, Eigen::Vector4d::Zero(), 0.0, 0.0, 0.2, 900.0, 10.0);
  EXPECT_NEAR(saw.saw_W, (0.2 * 900.0 + 100.0 * m.saw_resistance_ohm) / m.efficiency, 1e-9);
}

TEST(EnergyTest, IntegratesPowerIntoWattHoursPerBucket) {
  EnergyMeter<3> meter;
  const double dt_s = 1e-3;
  for (int k = 0; k < 3600 * 1000 / 10; ++k) meter.add(100.0, dt_s, 0);  // 100 W for 360 s
  for (int k = 0; k < 1000; ++k) meter.add(36.0, dt_s, 2);               // 36 W for 1 s
  EXPECT_NEAR(meter.bucket_Wh(0), 10.0, 1e-6);
  EXPECT_NEAR(meter.bucket_Wh(2), 0.01, 1e-9);
  EXPECT_DOUBLE_EQ(meter.bucket_Wh(1), 0.0);
  EXPECT_NEAR(meter.total_Wh(), 10.01, 1e-6);
}

TEST(JobConfigTest, ReadsBranchesAndLineAndSetsByIndex) {
  ASSERT_EQ(errorOf(kJob), "");
  const Scenario s = parseScenario("robot: " + (kRoot / "assets/robots/pruner.yaml").string() + "\n" + kJob,
                                   "inline.yaml", kRoot / "scenarios",
                                   {"tree.branches.1.diameter_m=0.08", "tree.branches.2.azimuth_deg=90"});
  ASSERT_EQ(s.tree.branches.size(), 3u);  // index 2 = size: appended
  EXPECT_DOUBLE_EQ(s.tree.branches[0].diameter_m, 0.03);
  EXPECT_DOUBLE_EQ(s.tree.branches[1].diameter_m, 0.08);
  EXPECT_DOUBLE_EQ(s.tree.branches[1].height_m, 2.5);  // the rest of the item kept
  EXPECT_DOUBLE_EQ(s.tree.branches[2].azimuth_deg, 90.0);
  ASSERT_EQ(s.power_line.points_m.size(), 2u);
  EXPECT_DOUBLE_EQ(s.power_line.points_m[1].x(), 5.0);
  // The expanded scenario reads back the same.
  const Scenario again = parseScenario(emitScenario(s), "expanded.yaml", kRoot / "scenarios");
  EXPECT_EQ(emitScenario(again), emitScenario(s));
}

TEST(JobConfigTest, RejectsBadIndexOneLinePointAndJobKeysElsewhere) {
  EXPECT_NE(errorOf(kJob, {"tree.branches.5.diameter_m=0.05"}).find("key 'tree.branches.5'"), std::string::npos);
  EXPECT_NE(errorOf(kJob, {"tree.branches.x.diameter_m=0.05"}).find("an item index"), std::string::npos);
  EXPECT_NE(errorOf(kJob, {"tree.branches.0.diameter_m=-1"}).find("tree.branches.0.diameter_m"), std::string::npos);
  EXPECT_NE(errorOf(kJob, {"power_line.points_m=[[0, 0, 1]]"}).find("two or more points"), std::string::npos);
  EXPECT_NE(errorOf(kJob, {"tree.branches.0.species=oak"}).find("tree.branches.0.species"), std::string::npos);
  EXPECT_NE(errorOf("tree: {branches: [{diameter_m: 0.03}]}\n").find("only read with mission.type pruning_job"),
            std::string::npos);
}

TEST(JobGeometryTest, StandOffFacesTheBranchFromOutside) {
  const Scenario s = parseScenario("robot: " + (kRoot / "assets/robots/pruner.yaml").string() + "\n" + kJob,
                                   "inline.yaml", kRoot / "scenarios");
  const JobGeometry g = jobGeometry(s);
  ASSERT_EQ(g.targets.size(), 2u);
  for (const JobTarget& t : g.targets) {
    // The blade's rim (centre + R along the heading) stands standoff_m off the bark at the cut.
    const Eigen::Matrix3d R = t.R_WT;
    const Vector3d rim = t.standoff_W_m + R * s.robot.saw().blade_centre_m + R * Vector3d(s.robot.saw().blade.blade_radius_m, 0, 0);
    const double d_cut = s.tree.branches[static_cast<std::size_t>(t.branch)].diameter_m;  // tapers a little
    EXPECT_NEAR((rim - t.cut_point_W_m).head<2>().norm(), s.mission.standoff_m + d_cut / 2.0, 0.01) << t.branch;
    // The stand-off is farther from the trunk than the branch: the robot comes from outside.
    EXPECT_GT(t.standoff_W_m.head<2>().norm(), t.base_W_m.head<2>().norm());
  }
  EXPECT_GT(g.route_world.ring_radius_m, s.tree.limb_length_m + g.robot_radius_m);
}

TEST(RobotHullTest, DiscsAndBoxesFromVerticesAndTheirDistances) {
  // A 16-gon disc of radius 0.3, 15 mm thick, at (0.4, 0.4, 0.08): a disc; a 0.4 x 0.1 x 0.1 box: a box.
  std::vector<Vector3d> disc, box;
  for (int k = 0; k < 16; ++k) {
    const double a = 2.0 * M_PI * k / 16.0;
    for (double z : {0.0725, 0.0875}) disc.emplace_back(0.4 + 0.3 * std::cos(a), 0.4 + 0.3 * std::sin(a), z);
  }
  for (double x : {-0.2, 0.2}) for (double y : {-0.05, 0.05}) for (double z : {-0.05, 0.05}) box.emplace_back(x, y, z);
  const RobotHull::Part d = hullPart(disc), b = hullPart(box);
  EXPECT_TRUE(d.disc);
  EXPECT_FALSE(b.disc);
  EXPECT_NEAR(d.radius_m, 0.3, 1e-12);
  // Beside the rim in its plane, above its face, inside it; beside the box's face and off its corner.
  EXPECT_NEAR(hullPartDistance_m(d, Vector3d(1.0, 0.4, 0.08)), 0.3, 1e-12);
  EXPECT_NEAR(hullPartDistance_m(d, Vector3d(0.4, 0.5, 0.28)), 0.28 - 0.0875, 1e-12);
  EXPECT_EQ(hullPartDistance_m(d, Vector3d(0.5, 0.4, 0.08)), 0.0);
  EXPECT_NEAR(hullPartDistance_m(b, Vector3d(0.0, 0.25, 0.0)), 0.2, 1e-12);
  EXPECT_NEAR(hullPartDistance_m(b, Vector3d(0.5, 0.05, 0.05 + 0.4)), 0.5, 1e-12);
}

TEST(RobotHullTest, APathIsBlockedExactlyWhereAPartComesWithinTheMargin) {
  // One box part 0.2 m on a side about the CoM, a vertical pole of radius 0.02 at x = 1, y = y_pole;
  // the robot flies along x from 0 to 2 at y = 0: it clears the pole when y_pole exceeds
  // 0.1 + 0.02 + margin, whatever its yaw about z does to a box of equal sides at 0 and 90 degrees.
  RobotHull hull;
  std::vector<Vector3d> box;
  for (double x : {-0.1, 0.1}) for (double y : {-0.1, 0.1}) for (double z : {-0.1, 0.1}) box.emplace_back(x, y, z);
  hull.parts.push_back(hullPart(box));
  hull.radius_m = std::sqrt(3.0) * 0.1;
  const double margin_m = 0.05;
  for (double y_pole : {0.16, 0.18}) {
    RouteWorld w;
    w.obstacles.push_back({Vector3d(1.0, y_pole, -2.0), Vector3d(1.0, y_pole, 2.0), 0.02, 5.0, 3});
    const std::vector<Vector3d> path = {Vector3d(0, 0, 0), Vector3d(2, 0, 0)};
    const bool expect_clear = y_pole > 0.1 + 0.02 + margin_m;
    for (double yaw : {0.0, M_PI / 2.0}) {
      EXPECT_EQ(hullPathClear(w, hull, path, yaw, -1, margin_m, 0.01), expect_clear) << y_pole << " " << yaw;
    }
    EXPECT_TRUE(hullPathClear(w, hull, path, 0.0, 3, margin_m)) << "the target's own parts are passed";
  }
}

TEST(JobGeometryTest, ATurnedApproachKeepsTheCutPointAndComesAlongItsHeading) {
  Scenario s = parseScenario("robot: " + (kRoot / "assets/robots/pruner.yaml").string() + "\n" + kJob,
                             "inline.yaml", kRoot / "scenarios");
  const JobGeometry straight = jobGeometry(s);
  s.tree.branches[0].approach_offset_rad = M_PI / 3.0;
  const JobGeometry turned = jobGeometry(s);
  const JobTarget& a = straight.targets[0];
  const JobTarget& b = turned.targets[0];
  // The branch stands where it stood: the cut at the same point, its own heading unchanged.
  EXPECT_LT((a.cut_point_W_m - b.cut_point_W_m).norm(), 1e-12);
  EXPECT_LT((a.tip_W_m - b.tip_W_m).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(a.branch_yaw_rad, b.branch_yaw_rad);
  EXPECT_NEAR(std::remainder(b.yaw_rad - a.yaw_rad, 2.0 * M_PI), M_PI / 3.0, 1e-12);
  // The stand-off, the approach and the entry on one line along the heading, the entry on the ring;
  // the stand-off as far from the cut point as the straight one.
  const Vector3d h = b.R_WT.col(0);
  ASSERT_TRUE(b.entry_W_m.has_value());
  EXPECT_FALSE(a.entry_W_m.has_value());
  for (const Vector3d& p : {b.approach_W_m, *b.entry_W_m}) {
    const Vector3d d = b.standoff_W_m - p;
    EXPECT_NEAR(d.cross(h).norm(), 0.0, 1e-9);
    EXPECT_GT(d.dot(h), 0.0);
  }
  EXPECT_NEAR((*b.entry_W_m - Vector3d(0, 0, b.entry_W_m->z())).head<2>().norm(), turned.route_world.ring_radius_m, 1e-9);
  EXPECT_NEAR((a.standoff_W_m - a.cut_point_W_m).norm(), (b.standoff_W_m - b.cut_point_W_m).norm(), 1e-3);
}
