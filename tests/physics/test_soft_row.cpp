// The implicit soft row (physics/soft_row.h) in Bullet: a body on a spring-damper row against a
// static anchor, no gravity. The row's force against the spring-damper law it stands for, and its
// stability on a body far too light for an explicit spring at the same step.
#include "physics/soft_row.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/ConstraintSolver/btGeneric6DofSpring2Constraint.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace skyprune::physics {
namespace {

// The forming kerf's walls at full engagement (cutting/kerf_restraint.h): k 1.5e5 N/m, c 300 N s/m.
constexpr double kK = 1.5e5, kC = 300.0;

/// A 2 cm box of mass m on a spring row along z from a static anchor, its rest at the anchor's
/// origin.
struct RowWorld {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btBoxShape shape{btVector3(0.01, 0.01, 0.01)};
  std::unique_ptr<btRigidBody> anchor, body;
  std::unique_ptr<btGeneric6DofSpring2Constraint> row;
  bool explicit_spring;

  RowWorld(double mass_kg, bool explicit_spring_row = false) : explicit_spring(explicit_spring_row) {
    world.setGravity(btVector3(0.0, 0.0, 0.0));
    anchor = std::make_unique<btRigidBody>(0.0, nullptr, nullptr);
    btVector3 inertia;
    shape.calculateLocalInertia(mass_kg, inertia);
    btRigidBody::btRigidBodyConstructionInfo info(mass_kg, nullptr, &shape, inertia);
    body = std::make_unique<btRigidBody>(info);
    body->setActivationState(DISABLE_DEACTIVATION);
    body->setDamping(0.0, 0.0);
    world.addRigidBody(body.get());
    // Frame A on the anchor, frame B at the body's centre: the row's axis z passes through the
    // centre of mass, so J M^-1 J^T is 1/m.
    row = std::make_unique<btGeneric6DofSpring2Constraint>(*anchor, *body, btTransform::getIdentity(),
                                                           btTransform::getIdentity());
    row->setLinearLowerLimit(btVector3(1.0, 1.0, 1.0));
    row->setLinearUpperLimit(btVector3(-1.0, -1.0, -1.0));
    row->setAngularLowerLimit(btVector3(1.0, 1.0, 1.0));
    row->setAngularUpperLimit(btVector3(-1.0, -1.0, -1.0));
    world.addConstraint(row.get(), true);
  }
  void start(double z_m, double vz_mps) {
    body->setCenterOfMassTransform(btTransform(btQuaternion::getIdentity(), btVector3(0.0, 0.0, z_m)));
    body->setLinearVelocity(btVector3(0.0, 0.0, vz_mps));
  }
  void step(double dt_s) {
    if (explicit_spring) {
      row->enableSpring(2, true);
      row->setStiffness(2, kK, false);
      row->setDamping(2, kC, false);
      row->setEquilibriumPoint(2, 0.0);
    } else {
      holdSpringRow(*row, 2, 0.0, kK, kC, dt_s);
    }
    world.stepSimulation(dt_s, 0);
  }
  double z() const { return body->getCenterOfMassPosition().z(); }
  double vz() const { return body->getLinearVelocity().z(); }
};

TEST(SoftRow, ErpAndCfmAreTheImplicitSpringDamper) {
  // ODE's ERP = h k / (h k + c); Bullet's joint CFM = m / (h (h k + c)) (soft_row.h).
  const SoftRow r = softRow(kK, kC, 1e-3, 1.0 / 0.003);
  EXPECT_NEAR(r.erp, 150.0 / 450.0, 1e-12);
  EXPECT_NEAR(r.cfm, 0.003 / (1e-3 * 450.0), 1e-12);
  EXPECT_TRUE(r.implicit);
  EXPECT_FALSE(softRow(kK, kC, 1e-3, 1.0 / 20.0).implicit);  // 20 kg: soft against the body
  EXPECT_FALSE(softRow(0.0, 0.0, 1e-3, 1.0).implicit);       // holds nothing
}

TEST(SoftRow, OneStepImpulseIsTheImplicitLaw) {
  // A 10 g body (cfm 0.011, 0.022 and 0.32 at 500 Hz, 1 kHz and 10 kHz: a soft row each time)
  // displaced 1 mm and moving: the row's force over the step, m (v' - v) / h, is
  // -k (x + h v') - c v' with v' the speed after the step. Tolerance: each of the solver's 10
  // iterations shrinks the row's impulse error by cfm (soft_row.h); measured 4e-5 at cfm 0.32
  // (cfm^10 = 1.1e-5), so cfm^8, and 1e-9 relative of rounding.
  const double m = 0.01;
  for (const double dt_s : {2e-3, 1e-3, 1e-4}) {
    const SoftRow soft = softRow(kK, kC, dt_s, 1.0 / m);
    ASSERT_TRUE(soft.implicit) << "dt " << dt_s;
    RowWorld w(m);
    const double x0 = 1e-3, v0 = 0.05;
    w.start(x0, v0);
    w.step(dt_s);
    const double v1 = w.vz();
    const double force_N = m * (v1 - v0) / dt_s;
    const double implicit_N = -kK * (x0 + dt_s * v1) - kC * v1;
    EXPECT_NEAR(force_N, implicit_N, (std::pow(soft.cfm, 8) + 1e-9) * std::abs(implicit_N)) << "dt " << dt_s;
    EXPECT_NEAR(w.z(), x0 + dt_s * v1, 1e-12) << "dt " << dt_s;
  }
}

TEST(SoftRow, HeavyBodyFeelsKxPlusCv) {
  // On a heavy body the row's force is the spring-damper's k x + c v at the start of the step, to
  // within what the body's own motion over the step changes (h k v + c F h / m): 20 kg at 1 kHz,
  // where it is Bullet's spring row, and 0.2 kg at 10 kHz, where it is the soft row.
  struct Case { double m_kg, dt_s; };
  for (const Case c : {Case{20.0, 1e-3}, Case{0.2, 1e-4}}) {
    RowWorld w(c.m_kg);
    const double x0 = 1e-3, v0 = 0.01;
    w.start(x0, v0);
    w.step(c.dt_s);
    const double force_N = c.m_kg * (w.vz() - v0) / c.dt_s;
    const double law_N = -(kK * x0 + kC * v0);
    const double tol_N = c.dt_s * kK * std::abs(v0) + kC * std::abs(law_N) * c.dt_s / c.m_kg + 1e-9;
    EXPECT_NEAR(force_N, law_N, tol_N) << "m " << c.m_kg << " dt " << c.dt_s;
    EXPECT_LT(tol_N, 0.4 * std::abs(law_N));  // the tolerance is a small part of the force
  }
}

/// The overdamped slow mode's decay rate of m x'' + c x' + k x = 0 (1/s).
double slowRate(double m) { return (kC - std::sqrt(kC * kC - 4.0 * m * kK)) / (2.0 * m); }

TEST(SoftRow, LightBodyIsStableWithoutChatter) {
  // The 3 g twig segment at the cut: c h / m is 200, 100 and 10 at 500 Hz, 1 kHz, 10 kHz, far past
  // an explicit spring's limit (about 2). Released 1 mm off its rest, the soft row brings it back
  // without the speed changing sign or the offset crossing rest (the spring-damper is overdamped,
  // damping ratio 7.1), and at 10 kHz along the slow mode, x0 exp(-s t) with s = 503/s: within 5 %
  // of x0 over 10 ms (implicit Euler's error on the slow mode, h s / 2 ~ 2.5 % per time constant).
  const double m = 0.003, x0 = 1e-3;
  for (const double dt_s : {2e-3, 1e-3, 1e-4}) {
    RowWorld w(m);
    w.start(x0, 0.0);
    int flips = 0;
    double v_prev = 0.0;
    for (int k = 1; k * dt_s <= 0.02 + 1e-12; ++k) {
      w.step(dt_s);
      if (k > 1 && w.vz() * v_prev < 0.0) ++flips;
      v_prev = w.vz();
      ASSERT_GE(w.z(), 0.0) << "dt " << dt_s << " t " << k * dt_s;
      ASSERT_LE(w.z(), x0) << "dt " << dt_s << " t " << k * dt_s;
      if (dt_s == 1e-4 && k * dt_s <= 0.01) {
        ASSERT_NEAR(w.z(), x0 * std::exp(-slowRate(m) * k * dt_s), 0.05 * x0) << "t " << k * dt_s;
      }
    }
    EXPECT_EQ(flips, 0) << "dt " << dt_s;
    EXPECT_LT(w.z(), 0.01 * x0) << "dt " << dt_s;  // home within 20 ms (exp(-10) on the slow mode)
  }
}

TEST(SoftRow, ExplicitSpringRowChattersOnTheLightBody) {
  // What the soft row replaces: Bullet's spring row, its limits off, on the same 3 g body at 1 kHz
  // (c h / m = 100) does not return quietly: the speed changes sign step after step.
  RowWorld w(0.003, true);
  w.start(1e-3, 0.0);
  int flips = 0;
  double v_prev = 0.0;
  for (int k = 1; k <= 20; ++k) {
    w.step(1e-3);
    if (k > 1 && w.vz() * v_prev < 0.0) ++flips;
    v_prev = w.vz();
  }
  EXPECT_GE(flips, 10);
}

}  // namespace
}  // namespace skyprune::physics
