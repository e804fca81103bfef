// Bullet's rigid-body rotation against an independent integrator (style.md point 11: "Bullet against an
// analytic integrator"; Drake's quadrotor_dynamics_test compares two implementations of one plant).
//
// The airframe floats (gravity 0, far above the ground) with an initial body rate and a known
// time-varying body torque. The reference integrates the same Newton-Euler equations
//   J w' = tau - w x J w,   q' = 1/2 q (x) (0, w)          (docs/model.md section 2, w in B)
// with RK4 at a step 10x finer than Bullet's. Bullet gets the torque once per physics step (the
// caller re-applies it before every step, Bullet holds it over the step and clears it), so the
// reference holds tau_B(t_n) constant over [t_n, t_n + dt) as well: the comparison then measures
// Bullet's integrator, not the sampling of the input.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <string>

#include "physics/world.h"

using skyprune::physics::AirframeBodyParams;
using skyprune::physics::BodyState;
using skyprune::physics::World;
using skyprune::physics::WorldParams;

// Attitude agreement after 1 s of tumbling at up to 2.2 rad/s under a varying torque. Bullet is a
// first-order (semi-implicit Euler, gyroscopic term implicit in B) integrator at dt = 1 ms: its
// global error is O(dt) times the angular acceleration (up to 2.2 rad/s^2 here), a few 1e-4 rad
// (measured 1.9e-4 rad with Bullet 3.24, halving with dt). 1e-3 rad is what the plant must give
// the controllers, whose attitude errors are ~1e-2 rad.
constexpr double kAttitudeTol_rad = 1e-3;
// Body-rate agreement: the same first-order error on w, bounded by dt * max|w'| = 2.2e-3 rad/s
// (measured 1.3e-3 rad/s). A wrong sign of w x Jw or a torque in the wrong frame misses by > 0.1.
constexpr double kRateTol_radps = 2.5e-3;
// RK4 at 0.1 ms on this smooth problem is accurate to ~1e-14: the reference is exact for the test.
constexpr double kReferenceStep_s = 1e-4;

static const Eigen::Vector3d kInertia_kgm2(0.45, 0.80, 1.20);
static const Eigen::Vector3d kInitialRate_B_radps(0.8, -0.5, 1.2);

static std::string airframeMesh() { return std::string(SKYPRUNE_SOURCE_DIR) + "/assets/meshes/airframe.obj"; }

static Eigen::Vector3d bodyTorque_Nm(double t_s) {
  return {0.5 * std::sin(3.0 * t_s), -0.3 * std::cos(2.0 * t_s), 0.2};
}

static double angleBetween_rad(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

// Euler rigid-body equations in B: returns w'.
static Eigen::Vector3d angularAcceleration(const Eigen::Vector3d& w, const Eigen::Vector3d& tau) {
  const Eigen::Vector3d Jw = kInertia_kgm2.cwiseProduct(w);
  return (tau - w.cross(Jw)).cwiseQuotient(kInertia_kgm2);
}

static Eigen::Vector4d quaternionRate(const Eigen::Vector4d& q_wxyz, const Eigen::Vector3d& w) {
  const Eigen::Quaterniond q(q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]);
  const Eigen::Quaterniond qd = q * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z());
  return 0.5 * Eigen::Vector4d(qd.w(), qd.x(), qd.y(), qd.z());
}

// One RK4 step of (q, w) under a constant body torque.
static void rk4Step(Eigen::Vector4d& q, Eigen::Vector3d& w, const Eigen::Vector3d& tau, double h) {
  const Eigen::Vector4d kq1 = quaternionRate(q, w);
  const Eigen::Vector3d kw1 = angularAcceleration(w, tau);
  const Eigen::Vector4d kq2 = quaternionRate(q + 0.5 * h * kq1, w + 0.5 * h * kw1);
  const Eigen::Vector3d kw2 = angularAcceleration(w + 0.5 * h * kw1, tau);
  const Eigen::Vector4d kq3 = quaternionRate(q + 0.5 * h * kq2, w + 0.5 * h * kw2);
  const Eigen::Vector3d kw3 = angularAcceleration(w + 0.5 * h * kw2, tau);
  const Eigen::Vector4d kq4 = quaternionRate(q + h * kq3, w + h * kw3);
  const Eigen::Vector3d kw4 = angularAcceleration(w + h * kw3, tau);
  q += h / 6.0 * (kq1 + 2.0 * kq2 + 2.0 * kq3 + kq4);
  w += h / 6.0 * (kw1 + 2.0 * kw2 + 2.0 * kw3 + kw4);
  q.normalize();
}

// The reference: tau_B(t_n) held over each physics step of dt_s, RK4 substeps inside.
static BodyState referenceAfter(const Eigen::Quaterniond& q0, double dt_s, int steps) {
  Eigen::Vector4d q(q0.w(), q0.x(), q0.y(), q0.z());
  Eigen::Vector3d w = kInitialRate_B_radps;
  const int sub = static_cast<int>(std::lround(dt_s / kReferenceStep_s));
  const double h = dt_s / sub;
  for (int n = 0; n < steps; ++n) {
    const Eigen::Vector3d tau = bodyTorque_Nm(n * dt_s);
    for (int k = 0; k < sub; ++k) rk4Step(q, w, tau, h);
  }
  BodyState s;
  s.q_WB = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  s.w_WB_B_radps = w;
  return s;
}

static BodyState bulletAfter(const Eigen::Quaterniond& q0, double rate_hz, int steps) {
  World world(WorldParams{.rate_hz = rate_hz, .gravity_mps2 = 0.0});
  BodyState initial;
  initial.p_WB_m = Eigen::Vector3d(0.0, 0.0, 50.0);  // far above the ground plane: no contact
  initial.q_WB = q0;
  initial.w_WB_B_radps = kInitialRate_B_radps;
  world.addAirframe(AirframeBodyParams{.mass_kg = 9.0, .inertia_kgm2 = kInertia_kgm2, .mesh_path = airframeMesh()},
                    initial);
  for (int n = 0; n < steps; ++n) {
    world.applyAirframeWrench_B(Eigen::Vector3d::Zero(), bodyTorque_Nm(n * world.dt_s()));
    world.step();
  }
  return world.airframeState();
}

TEST(WorldTest, RotationMatchesRk4NewtonEuler) {
  const Eigen::Quaterniond q0 = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()));
  const BodyState bullet = bulletAfter(q0, 1000.0, 1000);
  const BodyState ref = referenceAfter(q0, 1e-3, 1000);
  const double attitude_err = angleBetween_rad(bullet.q_WB, ref.q_WB);
  const double rate_err = (bullet.w_WB_B_radps - ref.w_WB_B_radps).norm();
  RecordProperty("attitude_error_rad", std::to_string(attitude_err));
  RecordProperty("rate_error_radps", std::to_string(rate_err));
  EXPECT_LT(attitude_err, kAttitudeTol_rad) << "Bullet vs RK4 attitude after 1 s";
  EXPECT_LT(rate_err, kRateTol_radps) << "Bullet w " << bullet.w_WB_B_radps.transpose() << " RK4 w "
                                      << ref.w_WB_B_radps.transpose();
  // The motion is not trivial: the body turned by far more than the tolerance.
  EXPECT_GT(angleBetween_rad(q0, ref.q_WB), 1.0);
  // Position untouched: no force, no gravity.
  EXPECT_LT((bullet.p_WB_m - Eigen::Vector3d(0.0, 0.0, 50.0)).norm(), 1e-12);
}

// Bullet's error is a discretisation error, not a modelling one: halving dt halves it (first
// order), so it vanishes in the limit. A wrong term would leave an error that does not shrink.
TEST(WorldTest, RotationErrorIsFirstOrderInStep) {
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  const double e1 = angleBetween_rad(bulletAfter(q0, 1000.0, 1000).q_WB, referenceAfter(q0, 1e-3, 1000).q_WB);
  const double e2 = angleBetween_rad(bulletAfter(q0, 2000.0, 2000).q_WB, referenceAfter(q0, 5e-4, 2000).q_WB);
  SCOPED_TRACE("error at 1 kHz " + std::to_string(e1) + " rad, at 2 kHz " + std::to_string(e2) + " rad");
  // First order: ratio 2 (measured 1.999); accept 1.8..2.2 for the O(dt^2) remainder.
  EXPECT_GT(e1 / e2, 1.8);
  EXPECT_LT(e1 / e2, 2.2);
}

