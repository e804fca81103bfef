// A cut-off piece of branch comes to rest on the ground and sleeps (Bullet stops computing it), and
// wakes when something lands on it. Sleeping only once still: below 0.05 m/s and 0.3 rad/s (Bullet's
// defaults are 0.8 m/s and 1 rad/s) for half a second (Bullet's default is 2 s).
#include <gtest/gtest.h>

#include <btBulletDynamicsCommon.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <vector>
#include <string>

#include "physics/tree.h"
#include "physics/world.h"

namespace {

using namespace skyprune::physics;

Eigen::Vector3d position(const btRigidBody& b) {
  const btVector3 p = b.getCenterOfMassPosition();
  return {p.x(), p.y(), p.z()};
}

TEST(PieceRestTest, AFallenPieceSleepsOnTheGroundAndWakesWhenHit) {
  World world(WorldParams{.rate_hz = 1000.0, .gravity_mps2 = 9.81});
  BodyState far_away;  // the airframe rests on the ground well away from the tree
  far_away.p_WB_m = Eigen::Vector3d(-5.0, 0.0, 0.4);
  world.addAirframe({9.0, Eigen::Vector3d(0.45, 0.80, 1.20), std::string(SKYPRUNE_SOURCE_DIR) + "/assets/meshes/airframe.obj"},
                    far_away);
  const auto mesh_dir = std::filesystem::temp_directory_path() / "skyprune_piece_rest";
  TreeParams tp;
  tp.mesh_dir = mesh_dir.string();
  {
    Tree tree(world, tp);
    // Cut across the branch 0.5 m up: the piece beyond falls 2 m to the ground.
    tree.separate(tp.base_W_m + Eigen::Vector3d(0.0, 0.0, 0.5), Eigen::Vector3d::UnitZ());
    const btRigidBody& piece = *tree.freePiece();
    ASSERT_TRUE(piece.isActive());
    double asleep_s = -1.0;
    for (int k = 0; k < 12000 && asleep_s < 0.0; ++k) {
      world.step();
      if (!piece.isActive()) asleep_s = 0.001 * (k + 1);
    }
    ASSERT_GT(asleep_s, 0.0) << "the piece never came to rest within 12 s: at " << position(piece).transpose()
                             << ", v " << piece.getLinearVelocity().length() << " m/s, w "
                             << piece.getAngularVelocity().length() << " rad/s";
    // On the ground (its CoM within its radius of it), and not before it could have fallen 2 m
    // (0.64 s) and stayed still for half a second.
    EXPECT_LT(position(piece).z(), 0.05);
    EXPECT_GT(asleep_s, 1.14);
    // Asleep, it stays exactly where it is.
    const Eigen::Vector3d rest = position(piece);
    for (int k = 0; k < 500; ++k) world.step();
    EXPECT_EQ(position(piece), rest);
    EXPECT_FALSE(piece.isActive());
    // A 5 kg ball dropped onto it from 0.5 m: the contact wakes it, and it is pushed.
    btSphereShape ball_shape(0.1);
    btTransform above;
    above.setIdentity();
    above.setOrigin(btVector3(rest.x(), rest.y(), rest.z() + 0.6));
    btDefaultMotionState ball_motion(above);
    btVector3 ball_inertia;
    ball_shape.calculateLocalInertia(5.0, ball_inertia);
    btRigidBody ball(btRigidBody::btRigidBodyConstructionInfo(5.0, &ball_motion, &ball_shape, ball_inertia));
    world.dynamics().addRigidBody(&ball);
    bool woke = false;
    for (int k = 0; k < 1000 && !woke; ++k) {
      world.step();
      woke = piece.isActive();
    }
    EXPECT_TRUE(woke);
    for (int k = 0; k < 200; ++k) world.step();
    EXPECT_GT((position(piece) - rest).norm(), 1e-5) << "moved by the ball (asleep, it did not move at all)";
    world.dynamics().removeRigidBody(&ball);
  }
  std::filesystem::remove_all(mesh_dir);
}

}  // namespace

namespace {

TEST(WorldSolverTest, SolverIterationsReachBulletAndFewerLeaveAChainLooser) {
  // A chain of four 1 kg links, 0.5 m apart, hung from a fixed point and released level: with one
  // solver iteration a step its joints open far wider than with Bullet's ten.
  auto worst_gap_m = [](int iterations) {
    World world(WorldParams{.rate_hz = 1000.0, .gravity_mps2 = 9.81, .solver_iterations = iterations});
    EXPECT_EQ(world.dynamics().getSolverInfo().m_numIterations, iterations);
    btSphereShape shape(0.02);
    btVector3 inertia;
    shape.calculateLocalInertia(1.0, inertia);
    constexpr int kLinks = 4;
    std::vector<std::unique_ptr<btDefaultMotionState>> motions;
    std::vector<std::unique_ptr<btRigidBody>> links;
    std::vector<std::unique_ptr<btPoint2PointConstraint>> joints;
    for (int i = 0; i < kLinks; ++i) {
      btTransform at;
      at.setIdentity();
      at.setOrigin(btVector3(0.5 * (i + 1), 0.0, 5.0));
      motions.push_back(std::make_unique<btDefaultMotionState>(at));
      links.push_back(std::make_unique<btRigidBody>(
          btRigidBody::btRigidBodyConstructionInfo(1.0, motions.back().get(), &shape, inertia)));
      links.back()->setActivationState(DISABLE_DEACTIVATION);
      world.dynamics().addRigidBody(links.back().get(), 0, 0);  // no contacts: joints only
      if (i == 0) {
        joints.push_back(std::make_unique<btPoint2PointConstraint>(*links[0], btVector3(-0.5, 0.0, 0.0)));
      } else {
        joints.push_back(std::make_unique<btPoint2PointConstraint>(*links[i - 1], *links[i], btVector3(0.25, 0.0, 0.0),
                                                                   btVector3(-0.25, 0.0, 0.0)));
      }
      world.dynamics().addConstraint(joints.back().get());
    }
    double worst_m = 0.0;
    for (int k = 0; k < 2000; ++k) {
      world.step();
      btVector3 prev(0.0, 0.0, 5.0);
      for (int i = 0; i < kLinks; ++i) {
        const btVector3 p = links[i]->getCenterOfMassPosition();
        worst_m = std::max(worst_m, std::abs((p - prev).length() - 0.5));
        prev = p;
      }
    }
    for (auto& j : joints) world.dynamics().removeConstraint(j.get());
    for (auto& b : links) world.dynamics().removeRigidBody(b.get());
    return worst_m;
  };
  const double one = worst_gap_m(1), ten = worst_gap_m(10);
  // Ten hold the whipping chain within 0.3 m of its length (0.22 m here, at the whip's end); one
  // lets it come apart (over 4 m).
  EXPECT_LT(ten, 0.3);
  EXPECT_GT(one, 5.0 * ten);
}

}  // namespace
