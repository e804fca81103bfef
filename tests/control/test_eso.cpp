// Extended state observer (docs/model.md §4): gains, convergence on a known plant, wrapping.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control/eso.h"

namespace skyprune::control {
namespace {

// Double integrator theta_dd = b0 u + F, integrated with RK4 substeps under a held u and F
// (for this plant RK4 is exact up to round-off).
struct DoubleIntegrator {
  double theta = 0.0, rate = 0.0;
  void step(double accel, double dt) {
    theta += rate * dt + 0.5 * accel * dt * dt;
    rate += accel * dt;
  }
};

TEST(EsoGains, BandwidthParameterisation) {
  EsoConfig c;
  c.bandwidth_radps.setConstant(80.0);
  c.type = EsoConfig::Type::Linear;
  const EsoGains lin = esoGains(c, 0);
  EXPECT_DOUBLE_EQ(lin.beta1, 240.0);
  EXPECT_DOUBLE_EQ(lin.beta2, 3.0 * 6400.0);
  EXPECT_DOUBLE_EQ(lin.beta3, 512000.0);
  c.type = EsoConfig::Type::Nonlinear;
  const EsoGains nl = esoGains(c, 0);
  EXPECT_DOUBLE_EQ(nl.beta1, 240.0);
  EXPECT_NEAR(nl.beta2, 3.0 * 6400.0 * std::pow(0.01, 0.5), 1e-9);
  EXPECT_NEAR(nl.beta3, 512000.0 * std::pow(0.01, 0.75), 1e-9);
}

TEST(EsoConfig, ValidateNamesKeyAndValue) {
  EsoConfig c;
  c.alpha1 = 1.5;
  try {
    c.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "eso.alpha1 = 1.5: expected a number in (0.0, 1.0]");
  }
  EXPECT_THROW(Eso(EsoConfig{}, 0, 0.0), std::invalid_argument);
  EsoConfig ok;
  EXPECT_NO_THROW(ok.validate());
}

class EsoConvergence : public testing::TestWithParam<EsoConfig::Type> {};

TEST_P(EsoConvergence, TracksConstantThenStepDisturbance) {
  // ESO at omega_o = 100 rad/s and h = 2 ms (omega_o h = 0.2), pitch inertia 0.8 kg m^2.
  constexpr double kDt_s = 0.002;
  constexpr int kSubsteps = 10;
  constexpr double kB0 = 1.0 / 0.8;
  constexpr double kF1 = 6.0, kF2 = -9.0;  // rad/s^2, step at t = 0.5 s
  constexpr double kStepTime_s = 0.5;
  // Acceptance: z3 within 10 % of F within 0.2 s of a change (~7 observer time constants 3/w).
  constexpr double kDisturbanceRelTol = 0.10;
  constexpr double kSettle_s = 0.2;
  // z2 after settling: the rate changes by (b0 u + F) h ~ 0.02 rad/s per period, and the
  // observer runs one period behind the measurement, so allow a few periods of that.
  constexpr double kRateTol_radps = 0.06;

  EsoConfig c;
  c.type = GetParam();
  c.bandwidth_radps.setConstant(100.0);
  Eso eso(c, 0, kB0);
  DoubleIntegrator plant;
  eso.reset(plant.theta);
  double u_prev = 0.0;
  double worst_dist_err = 0.0, worst_rate_err = 0.0;
  for (int k = 0; k < 500; ++k) {
    const double t = k * kDt_s;
    const Eso::Output z = eso.update({plant.theta, u_prev}, kDt_s);
    const double F = t < kStepTime_s ? kF1 : kF2;
    const bool settled = (t >= kSettle_s && t < kStepTime_s) || t >= kStepTime_s + kSettle_s;
    if (settled) {
      SCOPED_TRACE(testing::Message() << "t = " << t);
      EXPECT_NEAR(z.disturbance_radps2, F, kDisturbanceRelTol * std::abs(F));
      EXPECT_NEAR(z.rate_radps, plant.rate, kRateTol_radps);
      worst_dist_err = std::max(worst_dist_err, std::abs(z.disturbance_radps2 - F));
      worst_rate_err = std::max(worst_rate_err, std::abs(z.rate_radps - plant.rate));
    }
    // A known excitation, held over the period.
    const double u = 0.8 * std::sin(2.0 * std::numbers::pi * 3.0 * t);
    for (int s = 0; s < kSubsteps; ++s) plant.step(kB0 * u + F, kDt_s / kSubsteps);
    u_prev = u;
  }
  RecordProperty("worst_disturbance_error_radps2", std::to_string(worst_dist_err));
  RecordProperty("worst_rate_error_radps", std::to_string(worst_rate_err));
}

INSTANTIATE_TEST_SUITE_P(BothForms, EsoConvergence,
                         testing::Values(EsoConfig::Type::Nonlinear, EsoConfig::Type::Linear));

TEST(Eso, AngleErrorIsWrapped) {
  // A yaw angle crossing +-pi at constant rate must not disturb the observer.
  constexpr double kDt_s = 0.002;
  constexpr double kRate_radps = 1.0;
  constexpr double kTol = 1e-6;  // round-off on a ramp tracked in steady state
  EsoConfig c;
  c.type = EsoConfig::Type::Linear;
  Eso eso(c, 2, 1.0);
  double yaw = 3.0;
  // Start in the ramp's steady state (z1 one period ahead, see below) so any jump at the wrap
  // would stand out.
  eso.reset(yaw + kRate_radps * kDt_s, kRate_radps);
  for (int k = 0; k < 500; ++k) {
    yaw += kRate_radps * kDt_s;
    const double measured = std::remainder(yaw, 2.0 * std::numbers::pi);
    const Eso::Output z = eso.update({measured, 0.0}, kDt_s);
    ASSERT_NEAR(z.rate_radps, kRate_radps, kTol) << "k = " << k;
    ASSERT_LE(std::abs(z.disturbance_radps2), kTol) << "k = " << k;
  }
  // A ramp is tracked with z1 one period ahead of the sample it was corrected with.
  const double expected = std::remainder(yaw + kRate_radps * kDt_s, 2.0 * std::numbers::pi);
  EXPECT_NEAR(std::remainder(eso.state().angle_rad - expected, 2.0 * std::numbers::pi), 0.0, kTol);
}

}  // namespace
}  // namespace skyprune::control
