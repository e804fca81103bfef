// The power line's distance: exact against closed forms, and its motion bound (a body's last answer
// less how far it can have moved) never changing a running minimum: a body that turns and moves
// past the line, queried the way a job keeps its minimum, gives the same minimum, bit for bit and
// at the same step, as the exact distance every step, while most queries are answered by the bound.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "physics/line_distance.h"
#include "physics/world.h"

namespace {

using namespace skyprune::physics;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A static box in the world (a proxy in its broadphase), moved by hand.
struct Probe {
  explicit Probe(World& world, const btVector3& half_m) : shape(half_m), world_(world) {
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, &shape);
    body = std::make_unique<btRigidBody>(info);
    world.dynamics().addRigidBody(body.get());
  }
  ~Probe() { world_.dynamics().removeRigidBody(body.get()); }
  /// At p_W_m, turned by yaw about z after pitch about y (the box's long axis is its x).
  void place(const Eigen::Vector3d& p_W_m, double yaw_rad, double pitch_rad) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()));
    btTransform T;
    T.setOrigin(btVector3(p_W_m.x(), p_W_m.y(), p_W_m.z()));
    T.setRotation(btQuaternion(q.x(), q.y(), q.z(), q.w()));
    body->setWorldTransform(T);
  }
  btBoxShape shape;
  std::unique_ptr<btRigidBody> body;

 private:
  World& world_;
};

}  // namespace

// A 2 m x 0.1 m x 0.1 m box 1.5 m below a straight line along x: its distance is 1.5 m less its
// half height when flat under the line, less its half length when stood on end.
TEST(LineDistanceTest, ExactAgainstClosedForms) {
  World world(WorldParams{});
  Probe probe(world, btVector3(1.0, 0.05, 0.05));
  LineDistance line({Eigen::Vector3d(-10.0, 0.0, 3.0), Eigen::Vector3d(10.0, 0.0, 3.0)});
  probe.place(Eigen::Vector3d(0.0, 0.0, 1.5), 0.0, 0.0);
  // GJK's answer on boxes with Bullet's margin inside them: within 1e-6 m of the closed form.
  EXPECT_NEAR(line.distance_m(*probe.body, kInf), 1.5 - 0.05, 1e-6);
  probe.place(Eigen::Vector3d(0.0, 0.0, 1.5), 0.3, -M_PI / 2.0);  // long axis up
  EXPECT_NEAR(line.distance_m(*probe.body, kInf), 1.5 - 1.0, 1e-6);
}

// The box tumbles (yaw and pitch, up to 1.2 rad/s) along a path that passes under the line and away,
// sampled at 1 kHz: the bounded running minimum equals the exact one, every bounded answer is at
// most the exact distance (to GJK's tolerance), and most steps need no GJK at all.
TEST(LineDistanceTest, MotionBoundKeepsTheRunningMinimumExact) {
  World world(WorldParams{});
  Probe probe(world, btVector3(1.0, 0.05, 0.05));
  const std::vector<Eigen::Vector3d> points = {Eigen::Vector3d(-10.0, 3.0, 5.0), Eigen::Vector3d(0.0, 3.0, 5.5),
                                               Eigen::Vector3d(10.0, 3.0, 5.0)};
  LineDistance bounded(points), exact(points);
  double min_bounded = kInf, min_exact = kInf;
  int at_bounded = -1, at_exact = -1;
  const int steps = 20000;
  for (int k = 0; k < steps; ++k) {
    const double t_s = 1e-3 * k;
    probe.place(Eigen::Vector3d(-8.0 + 0.8 * t_s, 3.0 - 2.5 * std::cos(0.3 * t_s), 2.0 + 0.1 * t_s),
                2.0 * std::sin(0.5 * t_s), 1.2 * t_s);
    const double e = exact.distance_m(*probe.body, kInf);
    const double b = bounded.distance_m(*probe.body, min_bounded);
    ASSERT_LE(b, e + 1e-6) << "step " << k;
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
  EXPECT_LT(min_exact, 2.0);  // the path does come near the line
  const LineDistance::Stats st = bounded.stats();
  EXPECT_EQ(st.queries, steps);
  EXPECT_GT(st.motion_bound, steps / 2) << "the bound answered " << st.motion_bound << " of " << steps;
  EXPECT_EQ(exact.stats().motion_bound, 0);
}

// A body taken out of the world and another in its place (a new proxy) is never answered from the
// first one's last distance.
TEST(LineDistanceTest, NewProxyStartsAfresh) {
  World world(WorldParams{});
  LineDistance line({Eigen::Vector3d(-10.0, 0.0, 3.0), Eigen::Vector3d(10.0, 0.0, 3.0)});
  auto probe = std::make_unique<Probe>(world, btVector3(1.0, 0.05, 0.05));
  probe->place(Eigen::Vector3d(0.0, 0.0, -20.0), 0.0, 0.0);
  const double far_m = line.distance_m(*probe->body, kInf);
  btRigidBody* body = probe->body.get();
  world.dynamics().removeRigidBody(body);
  world.dynamics().addRigidBody(body);  // the same object, a new broadphase proxy
  probe->place(Eigen::Vector3d(0.0, 0.0, 2.0), 0.0, 0.0);
  // Not moved as far as the bound knows (a new proxy): the exact 1 m less the half height.
  EXPECT_NEAR(line.distance_m(*probe->body, far_m - 1.0), 0.95, 1e-6);
}
