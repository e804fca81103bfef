// The power line's motion bound on a real job: the airframe's poses of job_three_branches (every
// control tick, take-off to the flight home, three cuts and their back-offs) replayed against the
// line, the running minimum kept as the job keeps it (each query told the minimum so far) equals
// the exact distance's minimum, bit for bit and at the same tick.
#include "physics/line_distance.h"
#include "physics/world.h"
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <btBulletDynamicsCommon.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <vector>

using namespace skyprune;

namespace {
const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;

struct PoseRecorder final : sim::Observer {
  void onSample(const sim::Simulation& s) override { poses.push_back(s.state().truth); }
  std::vector<physics::BodyState> poses;
};
}  // namespace

TEST(JobLineBoundTest, BoundedMinimumOverAJobIsTheExactMinimum) {
  const sim::Scenario sc = sim::loadScenario(kRoot / "scenarios/job_three_branches.yaml");
  PoseRecorder rec;
  std::string mesh_path;
  {
    sim::Simulation sim(sc);
    sim.addObserver(rec, sim.controlDivisor());
    while (!sim.done()) sim.step();
    mesh_path = sim.airframeMeshPath();
  }
  ASSERT_GT(rec.poses.size(), 10000u);

  physics::World world(physics::WorldParams{});
  world.addAirframe({sc.robot.mass_kg, Eigen::Vector3d(0.45, 0.80, 1.20), mesh_path}, rec.poses.front());
  btRigidBody& body = world.airframeBody();
  physics::LineDistance bounded(sc.power_line.points_m), exact(sc.power_line.points_m);
  const double inf = std::numeric_limits<double>::infinity();
  double min_bounded = inf, min_exact = inf;
  std::size_t at_bounded = 0, at_exact = 0;
  for (std::size_t k = 0; k < rec.poses.size(); ++k) {
    const physics::BodyState& p = rec.poses[k];
    btTransform T;
    T.setOrigin(btVector3(p.p_WB_m.x(), p.p_WB_m.y(), p.p_WB_m.z()));
    T.setRotation(btQuaternion(p.q_WB.x(), p.q_WB.y(), p.q_WB.z(), p.q_WB.w()));
    body.setWorldTransform(T);
    const double e = exact.distance_m(body, inf);
    const double b = bounded.distance_m(body, min_bounded);
    // A bounded answer is a lower bound: at most the exact distance, to GJK's tolerance.
    ASSERT_LE(b, e + 1e-6) << "control tick " << k;
    if (e < min_exact) {
      min_exact = e;
      at_exact = k;
    }
    if (b < min_bounded) {
      min_bounded = b;
      at_bounded = k;
    }
  }
  EXPECT_EQ(min_bounded, min_exact);
  EXPECT_EQ(at_bounded, at_exact);
  // The bound does the work: most ticks need neither the GJK nor the box test.
  const physics::LineDistance::Stats st = bounded.stats();
  EXPECT_GT(st.motion_bound, st.queries / 2) << st.motion_bound << " of " << st.queries;
}
