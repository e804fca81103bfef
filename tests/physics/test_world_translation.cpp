// Bullet's translation and contact against closed forms: free fall, a body force turned into W by
// the attitude, hover under gravity, and coming to rest on the skids (docs/model.md section 2).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <string>

#include "physics/world.h"

using skyprune::physics::AirframeBodyParams;
using skyprune::physics::BodyState;
using skyprune::physics::World;
using skyprune::physics::WorldParams;

constexpr double kMass_kg = 9.0;
constexpr double kG_mps2 = 9.81;
// Round-off of a few hundred double additions of O(1) numbers: far below any physical effect.
constexpr double kRoundoff = 1e-9;
// Rest height on the ground: within 1 cm of airframeBottom_m() (the skids plus the 2 mm hull
// margin). Bullet's contact solver leaves a few mm of penetration or float at most; a hull inflated
// by Bullet's default 4 cm margin (the bug fixed in 34d6450) would miss by 3.8 cm.
constexpr double kRestHeightTol_m = 0.01;
// At rest: the contact solver leaves mm/s of jitter at most.
constexpr double kRestSpeedTol_mps = 0.01;

static std::string airframeMesh() { return std::string(SKYPRUNE_SOURCE_DIR) + "/assets/meshes/airframe.obj"; }

static BodyState stateAt(const Eigen::Vector3d& p_WB_m, const Eigen::Quaterniond& q_WB = Eigen::Quaterniond::Identity()) {
  BodyState s;
  s.p_WB_m = p_WB_m;
  s.q_WB = q_WB;
  return s;
}

static AirframeBodyParams airframe() {
  return AirframeBodyParams{.mass_kg = kMass_kg, .inertia_kgm2 = Eigen::Vector3d(0.45, 0.80, 1.20), .mesh_path = airframeMesh()};
}

// Semi-implicit (symplectic) Euler: v_{n+1} = v_n + a dt, p_{n+1} = p_n + v_{n+1} dt. After N steps
// the displacement is a dt^2 N (N+1)/2 = a t^2/2 + a t dt/2: the exact value plus a first-order
// excess of a t dt / 2 (2.45 mm for a fall of 0.5 s at 1 kHz).
TEST(WorldTest, FreeFallFollowsSemiImplicitEuler) {
  World world(WorldParams{.rate_hz = 1000.0, .gravity_mps2 = kG_mps2});
  world.addAirframe(airframe(), stateAt(Eigen::Vector3d(1.0, -2.0, 50.0)));
  constexpr int kSteps = 500;
  for (int n = 0; n < kSteps; ++n) world.step();
  const BodyState s = world.airframeState();
  const double t = kSteps * world.dt_s();
  const double drop = 50.0 - s.p_WB_m.z();
  const double exact = 0.5 * kG_mps2 * t * t;
  // Within the integrator's known first-order error of the analytic value ...
  EXPECT_NEAR(drop, exact, 0.5 * kG_mps2 * t * world.dt_s() + kRoundoff);
  // ... and, sharper, exactly the semi-implicit Euler sum (any other scheme or a stray force misses it).
  EXPECT_NEAR(drop, kG_mps2 * world.dt_s() * world.dt_s() * kSteps * (kSteps + 1) / 2.0, kRoundoff);
  EXPECT_NEAR(s.v_WB_W_mps.z(), -kG_mps2 * t, kRoundoff);
  EXPECT_NEAR(s.p_WB_m.x(), 1.0, kRoundoff);
  EXPECT_NEAR(s.p_WB_m.y(), -2.0, kRoundoff);
  EXPECT_LT(s.w_WB_B_radps.norm(), kRoundoff);
}

// Gravity is Bullet's own: an upward m g at the CoM holds the airframe still (mass from config).
TEST(WorldTest, WeightBalancedByUpwardForceHovers) {
  World world(WorldParams{.rate_hz = 1000.0, .gravity_mps2 = kG_mps2});
  world.addAirframe(airframe(), stateAt(Eigen::Vector3d(0.0, 0.0, 50.0)));
  for (int n = 0; n < 1000; ++n) {
    world.applyAirframeForce_W(Eigen::Vector3d(0.0, 0.0, kMass_kg * kG_mps2));
    world.step();
  }
  const BodyState s = world.airframeState();
  EXPECT_LT((s.p_WB_m - Eigen::Vector3d(0.0, 0.0, 50.0)).norm(), kRoundoff);
  EXPECT_LT(s.v_WB_W_mps.norm(), kRoundoff);
}

// A central force along +x_B on an airframe yawed +90 deg pushes along +y_W (R_WB e1 = e2), with
// a = F/m; the same force through an attitude with pitch moves it along x and z by cos/sin.
TEST(WorldTest, BodyForceIsRotatedIntoWorld) {
  constexpr double kForce_N = 9.0;  // a = 1 m/s^2
  constexpr int kSteps = 500;
  {
    World world(WorldParams{.rate_hz = 1000.0, .gravity_mps2 = 0.0});
    const Eigen::Quaterniond yaw90(Eigen::AngleAxisd(std::numbers::pi / 2.0, Eigen::Vector3d::UnitZ()));
    world.addAirframe(airframe(), stateAt(Eigen::Vector3d(0.0, 0.0, 50.0), yaw90));
    for (int n = 0; n < kSteps; ++n) {
      world.applyAirframeWrench_B(Eigen::Vector3d(kForce_N, 0.0, 0.0), Eigen::Vector3d::Zero());
      world.step();
    }
    const BodyState s = world.airframeState();
    const double t = kSteps * world.dt_s();
    const double a = kForce_N / kMass_kg;
    EXPECT_NEAR(s.v_WB_W_mps.y(), a * t, kRoundoff);
    EXPECT_NEAR(s.v_WB_W_mps.x(), 0.0, kRoundoff);
    EXPECT_NEAR(s.v_WB_W_mps.z(), 0.0, kRoundoff);
    EXPECT_NEAR(s.p_WB_m.y(), a * world.dt_s() * world.dt_s() * kSteps * (kSteps + 1) / 2.0, kRoundoff);
    EXPECT_NEAR(s.p_WB_m.x(), 0.0, kRoundoff);
    // A central force gives no torque: the attitude stays.
    EXPECT_LT(s.w_WB_B_radps.norm(), kRoundoff);
    EXPECT_LT(s.q_WB.angularDistance(yaw90), kRoundoff);
  }
  {
    // Pitch +0.4 rad (nose down): x_B = (cos, 0, -sin) in W.
    World world(WorldParams{.rate_hz = 1000.0, .gravity_mps2 = 0.0});
    const double pitch = 0.4;
    const Eigen::Quaterniond q(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()));
    world.addAirframe(airframe(), stateAt(Eigen::Vector3d(0.0, 0.0, 50.0), q));
    for (int n = 0; n < kSteps; ++n) {
      world.applyAirframeWrench_B(Eigen::Vector3d(kForce_N, 0.0, 0.0), Eigen::Vector3d::Zero());
      world.step();
    }
    const BodyState s = world.airframeState();
    const double v = kForce_N / kMass_kg * kSteps * world.dt_s();
    EXPECT_NEAR(s.v_WB_W_mps.x(), v * std::cos(pitch), kRoundoff);
    EXPECT_NEAR(s.v_WB_W_mps.y(), 0.0, kRoundoff);
    EXPECT_NEAR(s.v_WB_W_mps.z(), -v * std::sin(pitch), kRoundoff);
  }
}

// Dropped with its CoM 0.5 m above the ground the airframe lands on the skids and stays there:
// the CoM ends at the mesh's lowest point above the plane, at rest, level, with a contact.
TEST(WorldTest, DroppedAirframeRestsOnSkids) {
  World world(WorldParams{.rate_hz = 1000.0, .gravity_mps2 = kG_mps2});
  world.addAirframe(airframe(), stateAt(Eigen::Vector3d(0.0, 0.0, 0.5)));
  world.step();
  EXPECT_FALSE(world.airframeTouchesGround()) << "skids start 0.215 m above the ground";
  for (int n = 0; n < 2000; ++n) world.step();
  const BodyState s = world.airframeState();
  SCOPED_TRACE("rest z " + std::to_string(s.p_WB_m.z()) + " m, mesh bottom " +
               std::to_string(world.airframeBottom_m()) + " m");
  // Skids at z = -0.27 - 0.03/2 in the mesh, plus the hull margin. The mesh comes through assimp in
  // float (ai_real): 1e-6 m covers that rounding.
  EXPECT_NEAR(world.airframeBottom_m(), 0.285 + skyprune::physics::kHullMargin_m, 1e-6);
  EXPECT_TRUE(world.airframeTouchesGround());
  EXPECT_LT(s.v_WB_W_mps.norm(), kRestSpeedTol_mps);
  EXPECT_LT(s.w_WB_B_radps.norm(), kRestSpeedTol_mps);
  // Level on two parallel skids.
  EXPECT_GT((s.q_WB * Eigen::Vector3d::UnitZ()).z(), std::cos(0.01));
  EXPECT_NEAR(s.p_WB_m.z(), world.airframeBottom_m(), kRestHeightTol_m);
}

TEST(WorldTest, NoGroundContactFarAbove) {
  World world(WorldParams{.rate_hz = 1000.0, .gravity_mps2 = kG_mps2});
  world.addAirframe(airframe(), stateAt(Eigen::Vector3d(0.0, 0.0, 50.0)));
  for (int n = 0; n < 10; ++n) {
    world.step();
    EXPECT_FALSE(world.airframeTouchesGround());
  }
}
