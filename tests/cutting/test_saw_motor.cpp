// Saw motor (docs/model.md §8): constants, equilibria, the current limit, stall, and friction that never
// reverses the blade; the stepper against analytic solutions.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "cutting/saw_motor.h"

namespace skyprune::cutting {
namespace {

constexpr double kDt_s = 1e-3;

// Equilibrium speed, unsaturated current: K_t (V - K_e w) / R = c w + tau.
double steadySpeed(const SawMotorConfig& c, double resist_Nm) {
  const double k = c.torqueConstant_NmpA();
  return (k * c.supply_V / c.resistance_ohm - resist_Nm) / (k * k / c.resistance_ohm + c.viscous_Nmspr);
}

SawMotor::Output run(SawMotor& m, const SawMotor::Input& in, double duration_s) {
  SawMotor::Output out{};
  const int steps = static_cast<int>(std::lround(duration_s / kDt_s));
  for (int k = 0; k < steps; ++k) out = m.update(in, kDt_s);
  return out;
}

TEST(SawMotorConfig, Constants) {
  const SawMotorConfig c;
  EXPECT_NEAR(c.torqueConstant_NmpA(), 60.0 / (2.0 * std::numbers::pi * 400.0), 1e-15);
  EXPECT_NEAR(c.noLoadSpeed_radps(), 22.2 * 400.0 * 2.0 * std::numbers::pi / 60.0, 1e-9);
  // docs/model.md §10: ~8900 rpm no-load, ~70 m/s rim with the 75 mm blade radius.
  EXPECT_NEAR(c.noLoadSpeed_radps() * 60.0 / (2.0 * std::numbers::pi), 8900.0, 50.0);
  EXPECT_NEAR(c.noLoadSpeed_radps() * 0.075, 70.0, 1.0);
}

TEST(SawMotor, NoLoadEquilibriumIsIdealSpeedLessFriction) {
  // Backward Euler's fixed point is the continuous equilibrium, so after ~60 time constants
  // (J R / K^2 ~ 46 ms) the speed matches it to round-off.
  constexpr double kRelTol = 1e-9;
  const SawMotorConfig c;
  SawMotor m(c);
  const SawMotor::Output out = run(m, {true, 0.0, 0.0}, 3.0);
  const double w = steadySpeed(c, c.coulomb_Nm);
  EXPECT_NEAR(out.speed_radps, w, kRelTol * w);
  EXPECT_LT(out.speed_radps, c.noLoadSpeed_radps());
  EXPECT_GT(out.speed_radps, 0.99 * c.noLoadSpeed_radps());  // friction costs < 1 %
  const double k = c.torqueConstant_NmpA();
  EXPECT_NEAR(out.current_A, (c.coulomb_Nm + c.viscous_Nmspr * w) / k, 1e-6);
  EXPECT_DOUBLE_EQ(out.reaction_on_mount_Nm, -out.motor_torque_Nm);
  EXPECT_FALSE(out.stalled);
  // Flywheel: 0.5 J w^2 ~ 280 J (docs/model.md says ~200 J).
  EXPECT_NEAR(m.kineticEnergy_J(), 0.5 * c.inertia_kgm2 * w * w, 1e-9);
  EXPECT_NEAR(m.kineticEnergy_J(), 280.0, 5.0);
}

TEST(SawMotor, SteadyCurrentUnderLoadBelowLimit) {
  // Under a load tau the current settles where K_t i = tau + friction, i.e. i - i_friction = tau / K_t.
  constexpr double kCurrentTol_A = 1e-6;
  const SawMotorConfig c;
  const double k = c.torqueConstant_NmpA();
  for (double load : {0.1, 0.3, 0.5, 0.65}) {
    SCOPED_TRACE(load);
    SawMotor m(c);
    m.reset(c.noLoadSpeed_radps());
    const SawMotor::Output out = run(m, {true, load, 0.0}, 3.0);
    const double w = steadySpeed(c, c.coulomb_Nm + load);
    ASSERT_LT((c.supply_V - k * w) / c.resistance_ohm, c.current_limit_A);  // below the limit
    EXPECT_NEAR(out.speed_radps, w, 1e-9 * w);
    const double i_friction = (c.coulomb_Nm + c.viscous_Nmspr * w) / k;
    EXPECT_NEAR(out.current_A - i_friction, load / k, kCurrentTol_A);
    EXPECT_FALSE(out.stalled);
  }
}

TEST(SawMotor, CurrentLimitedSpinUpMatchesAnalytic) {
  // From rest the current sits at I_max until w_lo = (V - R I_max) / K_e (880 rad/s):
  // J w' = a - c w, a = K_t I_max - tau_c, so w(t) = (a / c)(1 - exp(-c t / J)).
  // Backward Euler's global error is ~ t dt |w''| / 2, w'' = -(c / J) w' ~ -17 rad/s^3: ~5e-3 rad/s
  // at t = 0.6 s; allow 1.5x that.
  constexpr double kTol_radps = 1.5 * 0.6 * 1e-3 * 17.0 / 2.0;
  const SawMotorConfig c;
  SawMotor m(c);
  const double a = c.torqueConstant_NmpA() * c.current_limit_A - c.coulomb_Nm;
  const double tau = c.inertia_kgm2 / c.viscous_Nmspr;
  for (int k = 1; k <= 600; ++k) {
    const SawMotor::Output out = m.update({true, 0.0, 0.0}, kDt_s);
    EXPECT_DOUBLE_EQ(out.current_A, c.current_limit_A);
  }
  const double w = a / c.viscous_Nmspr * (1.0 - std::exp(-0.6 / tau));
  EXPECT_NEAR(m.speed_radps(), w, kTol_radps);
}

TEST(SawMotor, LoadAboveLimitTorqueStallsAndHolds) {
  // K_t I_max = 0.716 N m; a 0.9 N m load decelerates the blade at ~(0.9 + 0.03 - 0.72) / J
  // ~ 320 rad/s^2 once current-limited: below the stall speed (232 rad/s) within ~2.5 s, then to rest,
  // where it stays (the drive at zero speed cannot overcome the load).
  const SawMotorConfig c;
  SawMotor m(c);
  m.reset(steadySpeed(c, c.coulomb_Nm));
  double prev = m.speed_radps();
  double t_stall = -1.0;
  for (int k = 1; k <= 4000; ++k) {
    const SawMotor::Output out = m.update({true, 0.9, 0.0}, kDt_s);
    ASSERT_LE(out.speed_radps, prev);
    ASSERT_GE(out.speed_radps, 0.0);
    prev = out.speed_radps;
    if (out.stalled && t_stall < 0.0) t_stall = k * kDt_s;
  }
  EXPECT_GT(t_stall, 1.5);
  EXPECT_LT(t_stall, 3.0);
  const SawMotor::Output out = run(m, {true, 0.9, 0.0}, 1.0);
  EXPECT_EQ(out.speed_radps, 0.0);
  EXPECT_TRUE(out.stalled);
  EXPECT_DOUBLE_EQ(out.current_A, c.current_limit_A);  // a stalled motor draws its limit
  EXPECT_DOUBLE_EQ(out.reaction_on_mount_Nm, -c.torqueConstant_NmpA() * c.current_limit_A);
  // Lift the load below the stall torque and it restarts.
  EXPECT_GT(run(m, {true, 0.3, 0.0}, 0.1).speed_radps, 0.0);
}

TEST(SawMotor, FrictionAndBrakeNeverReverseTheBlade) {
  const SawMotorConfig c;
  SawMotor m(c);
  m.reset(500.0);
  // A 30 N m jam stops 500 rad/s in J w / tau ~ 11 ms, landing on zero, not below.
  SawMotor::Output out = run(m, {false, 0.0, 30.0}, 0.02);
  EXPECT_EQ(out.speed_radps, 0.0);
  EXPECT_EQ(out.current_A, 0.0);
  out = run(m, {false, 0.0, 30.0}, 0.5);
  EXPECT_EQ(out.speed_radps, 0.0);
  EXPECT_FALSE(out.stalled);  // disabled: not a stall
}

TEST(SawMotor, CoastDownMatchesAnalytic) {
  // Disabled: J w' = -tau_c - c w  =>  w(t) = (w0 + tau_c / c) exp(-c t / J) - tau_c / c.
  // Backward Euler's global error ~ t dt |w''| / 2 with w'' = (c / J)^2 (w0 + tau_c / c) ~ 0.69
  // rad/s^3: 1.7e-3 rad/s after 5 s; allow 1.5x that.
  constexpr double kTol_radps = 1.5 * 5.0 * 1e-3 * 0.69 / 2.0;
  const SawMotorConfig c;
  SawMotor m(c);
  m.reset(900.0);
  const double t = 5.0;
  run(m, {false, 0.0, 0.0}, t);
  const double b = c.coulomb_Nm / c.viscous_Nmspr;
  const double w = (900.0 + b) * std::exp(-c.viscous_Nmspr * t / c.inertia_kgm2) - b;
  EXPECT_NEAR(m.speed_radps(), w, kTol_radps);
}

TEST(SawMotor, StableAndMonotoneAtCoarseSteps) {
  // Backward Euler: even at dt = 0.1 s (2x the electrical time constant) the approach to the
  // equilibrium neither overshoots nor oscillates.
  const SawMotorConfig c;
  SawMotor m(c);
  const double w_eq = steadySpeed(c, c.coulomb_Nm);
  double prev = 0.0;
  for (int k = 0; k < 100; ++k) {
    const double w = m.update({true, 0.0, 0.0}, 0.1).speed_radps;
    EXPECT_GE(w, prev);
    EXPECT_LE(w, w_eq * (1.0 + 1e-12));
    prev = w;
  }
  EXPECT_NEAR(prev, w_eq, 1e-6 * w_eq);
}

TEST(SawMotor, RegeneratesAboveNoLoadSpeed) {
  const SawMotorConfig c;
  SawMotor m(c);
  m.reset(1.05 * c.noLoadSpeed_radps());
  const SawMotor::Output out = m.update({true, 0.0, 0.0}, kDt_s);
  EXPECT_LT(out.current_A, 0.0);
  EXPECT_LT(out.speed_radps, 1.05 * c.noLoadSpeed_radps());
}

TEST(SawMotorConfig, ValidateNamesKeyAndValue) {
  EXPECT_NO_THROW(SawMotorConfig{}.validate());
  SawMotorConfig c;
  c.stall_fraction = 1.5;
  try {
    c.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "saw.stall_fraction = 1.5: expected a number in (0.0, 1.0)");
  }
  c = {};
  c.resistance_ohm = 0.0;
  EXPECT_THROW(SawMotor{c}, std::invalid_argument);
}

}  // namespace
}  // namespace skyprune::cutting
