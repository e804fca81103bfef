// The forming kerf in Bullet (docs/model.md §8): with the blade in the wood short of the engagement
// depth, a sideways push moves the robot as if nothing held the blade; past it the kerf joint holds
// the blade where it is. The whole cut world (airframe, blade on its hinge, tree), without gravity
// so that only the push acts.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <btBulletDynamicsCommon.h>

#include "../physics/cut_world.h"
#include "cutting/cut_engine.h"

namespace skyprune::cutting {
namespace {

using physics::test_support::CutWorld;

struct Push {
  bool formed;
  double sideways_m;  // of the airframe's contact point, after the push
};

// The airframe placed so that the blade's rim is depth_m into the branch at the cut 0.5 m up (the
// tree's default layout: base (1, 0, 2), 10 deg lean about +y, 45 to 15 mm taper over 3.3 m), the
// blade spinning at 900 rad/s with its motor on and no feed; then 0.1 s of a 5 N push along +y
// (sideways in the blade plane: the direction of the main cutting force) at the contact point.
Push pushSideways(double depth_m, const std::string& name) {
  const auto [q, D, half_width_x] = physics::test_support::defaultBranchSection(0.5);
  const SawGeometry saw;
  const Eigen::Vector3d centre_B(0.625, 0.0, -0.12);  // SawBodyParams' default
  // In the horizontal blade plane through q, the branch section is an ellipse (lean 10 deg): its
  // near edge is half_width_x = D / (2 cos lean) from the axis along x.
  const Eigen::Vector3d centre_W(q.x() - half_width_x - saw.blade_radius_m + depth_m, 0.0, q.z());
  CutWorld w(physics::WorldParams{.rate_hz = 1000.0, .gravity_mps2 = 0.0}, centre_W - centre_B,
             Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), name);
  CutEngineParams p;
  p.species = {"eucalyptus", 900.0, 55e6, 12e9, 33.0, 0.6, 0.3};  // assets/wood_species.yaml
  CutEngine engine(w.world, *w.saw, *w.tree, p);
  w.saw->setSpeed(900.0);
  engine.setMotorEnabled(true);
  btRigidBody& frame = w.world.airframeBody();
  const btVector3 contact_B(0.625 + saw.blade_radius_m, 0.0, -0.12);
  auto contact_W = [&] { return frame.getCenterOfMassTransform() * contact_B; };
  const double t_settle_s = 0.02;
  btVector3 start(0.0, 0.0, 0.0);
  for (int k = 0; k < 120; ++k) {
    const double t_s = k * 1e-3;
    engine.beforeStep(t_s, 1e-3);
    if (t_s >= t_settle_s) {
      if (start.isZero()) start = contact_W();
      frame.applyForce(btVector3(0.0, 5.0, 0.0), contact_W() - frame.getCenterOfMassPosition());
    }
    w.world.step();
    engine.afterStep(t_s + 1e-3);
  }
  EXPECT_TRUE(engine.status().engaged) << "the blade should be in the wood at " << depth_m << " m";
  return {engine.status().kerf_formed, contact_W().y() - start.y()};
}

TEST(KerfForming, TheBladeSkatesBeforeTheKerfHoldsItAndIsHeldAfter) {
  // A free airframe under 5 N at 0.7 m from its CoM for 0.1 s: the contact point's sideways
  // acceleration is F (1/m + r^2/J_zz) ~ 5 (1/9.25 + 0.49/1.3) = 2.4 m/s^2, so about 12 mm.
  const Push shallow = pushSideways(1.0e-3, "kerf_forming_shallow");
  EXPECT_FALSE(shallow.formed);
  // The wood resists only what the rim would cut (~5 N s/m x v at 1 mm): within 25 % of free.
  EXPECT_GT(shallow.sideways_m, 9.0e-3);  // measured 11.2 mm
  RecordProperty("shallow_sideways_mm", std::to_string(shallow.sideways_m * 1e3));
  const Push deep = pushSideways(7.0e-3, "kerf_forming_deep");
  RecordProperty("deep_sideways_mm", std::to_string(deep.sideways_m * 1e3));
  EXPECT_TRUE(deep.formed);
  // Held by the kerf joint: the constraint's drift under a 5 N push, a few micrometres.
  EXPECT_LT(std::abs(deep.sideways_m), 0.1e-3);  // measured 0.4 um
}

TEST(KerfForming, ABladeBackInItsKerfIsHeldByItAndCutsOnlyBelowItsBottom) {
  // The blade flown into the wood at 5 cm/s to 7 mm deep (past the 5 mm at which the kerf holds
  // it), then out of the kerf along the feed and back in at 5 cm/s. The kerf stays in the wood: back in, its walls
  // hold the blade from the first touch, and the teeth meet wood only where they pass the kerf's
  // old bottom (docs/model.md section 8, "The kerf in the wood").
  const double depth_m = 7.0e-3, start_depth_m = -1.0e-3;
  const auto [q, D, half_width_x] = physics::test_support::defaultBranchSection(0.5);
  const SawGeometry saw;
  const Eigen::Vector3d centre_B(0.625, 0.0, -0.12);
  const Eigen::Vector3d centre_W(q.x() - half_width_x - saw.blade_radius_m + start_depth_m, 0.0, q.z());
  CutWorld w(physics::WorldParams{.rate_hz = 1000.0, .gravity_mps2 = 0.0}, centre_W - centre_B,
             Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), "kerf_kept");
  CutEngineParams p;
  p.species = {"eucalyptus", 900.0, 55e6, 12e9, 33.0, 0.6, 0.3};  // assets/wood_species.yaml
  CutEngine engine(w.world, *w.saw, *w.tree, p);
  w.saw->setSpeed(900.0);
  engine.setMotorEnabled(true);
  btRigidBody& frame = w.world.airframeBody();
  int k = 0;
  // Flies the airframe at v along x (the feed) for n steps; calls check after each step.
  auto fly = [&](double v_mps, int n, const auto& check) {
    for (int i = 0; i < n; ++i, ++k) {
      const double t_s = k * 1e-3;
      engine.beforeStep(t_s, 1e-3);
      frame.setLinearVelocity(btVector3(v_mps, 0.0, 0.0));
      frame.setAngularVelocity(btVector3(0.0, 0.0, 0.0));
      w.world.step();
      engine.afterStep(t_s + 1e-3);
      check(engine.status());
    }
  };
  fly(0.05, 160, [](const CutStatus&) {});  // 8 mm in
  fly(0.0, 20, [](const CutStatus&) {});
  ASSERT_TRUE(engine.status().kerf_formed);
  const double bottom_m = engine.status().depth_m;
  ASSERT_NEAR(bottom_m, depth_m, 0.5e-3);
  fly(-0.05, 240, [](const CutStatus&) {});  // 12 mm back: out of the wood
  ASSERT_FALSE(engine.status().engaged);
  int above = 0, below = 0;
  bool held_at_reentry = false, reentered = false;
  fly(0.05, 300, [&](const CutStatus& s) {  // 15 mm forward: 3 mm past the old bottom
    if (!s.engaged) return;
    if (!reentered) held_at_reentry = s.kerf_formed;
    reentered = true;
    // Depth and forces as beforeStep saw them, at the start of the step.
    if (s.depth_m < bottom_m - 0.1e-3 && s.main_force_N == 0.0) ++above;
    if (s.depth_m > bottom_m + 0.5e-3 && s.main_force_N > 0.0) ++below;
  });
  EXPECT_TRUE(reentered);
  EXPECT_TRUE(held_at_reentry) << "a new kerf would form over 5 mm; the kept one holds at once";
  EXPECT_GT(above, 100) << "no wood above the kerf's bottom: ~6 mm at 5 cm/s is ~120 steps";
  EXPECT_GT(below, 30) << "past the bottom the teeth cut: 2.5 mm at 5 cm/s is ~50 steps";
  EXPECT_EQ(engine.status().failure, CutFailure::None);
}

}  // namespace
}  // namespace skyprune::cutting
