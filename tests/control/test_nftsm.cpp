// NFTSM attitude law (docs/model.md §5) on the nominal double integrator: closed-loop convergence,
// finite time on the surface, step response of the default gains, and ESO-NFTSM disturbance
// rejection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "control/eso.h"
#include "control/math_util.h"
#include "control/nftsm.h"

namespace skyprune::control {
namespace {

constexpr double kInertia_kgm2 = 0.8;  // pitch, docs/model.md §10
constexpr double kB0 = 1.0 / kInertia_kgm2;

struct Plant {
  double theta, rate;
  // Exact zero-order-hold step of J theta_dd = u + J F.
  void step(double torque_Nm, double F_radps2, double dt) {
    const double acc = torque_Nm / kInertia_kgm2 + F_radps2;
    theta += rate * dt + 0.5 * acc * dt * dt;
    rate += acc * dt;
  }
};

/// The law's reference gain set (docs/model.md section 5) on every axis: the robot's own defaults
/// differ per axis (yaw's terminal term is slower), the law is the same. These tests fly axis 0.
NftsmConfig reference() {
  NftsmConfig c;
  c.k2.setConstant(0.1);
  return c;
}

NftsmAxis::Input regulate(const Plant& p, double ref_rad) {
  return {p.theta, p.rate, ref_rad, 0.0, 0.0, 0.0, kB0};
}

TEST(Nftsm, ValidateNamesKeyAndValue) {
  NftsmConfig c;
  c.g2[1] = 2.5;
  try {
    c.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "nftsm.g2[1] = 2.5: expected a number in (1.0, 2.0)");
  }
  NftsmConfig c1;
  c1.g1[2] = 1.5;  // must exceed g2 = 5/3
  EXPECT_THROW(NftsmAxis(c1, 0), std::invalid_argument);  // any axis' bad gain is a bad config
  NftsmConfig c2;
  c2.phi[0] = 0.0;
  EXPECT_THROW(c2.validate(), std::invalid_argument);
  EXPECT_NO_THROW(NftsmConfig{}.validate());
}

TEST(Nftsm, LawMatchesModelEquation) {
  // One evaluation of the docs/model.md §5 formula written out by hand.
  constexpr double kTol = 1e-12;
  const NftsmConfig c = reference();
  const NftsmAxis law(c, 0);
  const NftsmAxis::Input in{0.1, -0.3, 0.05, 0.2, 1.5, 0.7, 1.25};
  const NftsmAxis::Output out = law.update(in);
  const double e1 = 0.05, e2 = -0.5;
  const double s = e1 + 1.0 * e1 * e1 + 0.1 * -std::pow(0.5, 5.0 / 3.0);
  const double eq = (1.0 + 1.0 * 2.0 * e1) * -std::pow(0.5, 1.0 / 3.0) / (0.1 * 5.0 / 3.0);
  const double u = (1.5 - 0.7 - eq - 10.0 * std::clamp(s / 0.02, -1.0, 1.0) - 50.0 * s) / 1.25;
  EXPECT_NEAR(out.e1_rad, e1, kTol);
  EXPECT_NEAR(out.e2_radps, e2, kTol);
  EXPECT_NEAR(out.s, s, kTol);
  EXPECT_NEAR(out.u, u, kTol);
  // Bounded at e2 = 0: no singular |e2|^(1-g2) term.
  const NftsmAxis::Output at_zero = law.update({0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0});
  EXPECT_TRUE(std::isfinite(at_zero.u));
}

TEST(Nftsm, SlidingTimeBoundFormula) {
  const NftsmConfig c = reference();
  const double e0 = 0.2;
  const double expected = (5.0 / 3.0) / (2.0 / 3.0) * std::pow(0.1, 0.6) * std::pow(0.2, 0.4);
  EXPECT_NEAR(nftsmSlidingTimeBound_s(c, 0, e0), expected, 1e-12);
  EXPECT_NEAR(nftsmSlidingTimeBound_s(c, 0, -e0), expected, 1e-12);
  EXPECT_EQ(nftsmSlidingTimeBound_s(c, 0, 0.0), 0.0);
}

TEST(Nftsm, ConvergesFromManyInitialErrors) {
  // Seeded sweep of initial errors, control at 1 kHz, unbounded torque (the law, not the mixer).
  constexpr double kDt_s = 0.001;
  constexpr double kHorizon_s = 1.5;
  // Final errors: well inside the boundary layer, which ends the finite-time convergence.
  constexpr double kAngleTol_rad = 1e-3;
  constexpr double kRateTol_radps = 1e-2;
  const NftsmAxis law(reference(), 0);
  std::mt19937 rng(2019);
  std::uniform_real_distribution<double> angle(-0.6, 0.6), rate(-2.0, 2.0), ref(-0.3, 0.3);
  for (int trial = 0; trial < 40; ++trial) {
    const double r = ref(rng);
    Plant p{r + angle(rng), rate(rng)};
    SCOPED_TRACE(testing::Message() << "trial " << trial << ": ref = " << r
                                    << ", theta0 = " << p.theta << ", rate0 = " << p.rate);
    for (int k = 0; k < static_cast<int>(kHorizon_s / kDt_s); ++k)
      p.step(law.update(regulate(p, r)).u, 0.0, kDt_s);
    EXPECT_NEAR(p.theta, r, kAngleTol_rad);
    EXPECT_NEAR(p.rate, 0.0, kRateTol_radps);
  }
}

TEST(Nftsm, OnSurfaceReachesOriginWithinBound) {
  // Start exactly on s = 0 and check e1 reaches ~0 no later than the finite-time bound.
  constexpr double kDt_s = 1e-4;  // fine step: the bound is a continuous-time result
  constexpr double kZero_rad = 1e-4;
  constexpr double kTimeSlack = 1.02;  // discretisation allowance on the bound
  const NftsmConfig c = reference();
  const NftsmAxis law(c, 0);
  for (double e0 : {0.02, 0.1, 0.2, -0.3, 0.5}) {
    // s = 0 => k2 sig^g2(e2) = -(e1 + k1 sig^g1(e1)).
    const double e2_0 = -sig((e0 + c.k1[0] * sig(e0, c.g1[0])) / c.k2[0], 1.0 / c.g2[0]);
    Plant p{e0, e2_0};
    const double bound = nftsmSlidingTimeBound_s(c, 0, e0);
    SCOPED_TRACE(testing::Message() << "e1(0) = " << e0 << ", e2(0) = " << e2_0
                                    << ", bound = " << bound << " s");
    ASSERT_NEAR(law.update(regulate(p, 0.0)).s, 0.0, 1e-12);
    double t_reach = -1.0;
    double max_abs_s = 0.0;
    const int steps = static_cast<int>(2.0 * bound / kDt_s) + 10;
    for (int k = 0; k < steps; ++k) {
      if (std::abs(p.theta) <= kZero_rad) {
        t_reach = k * kDt_s;
        break;
      }
      const NftsmAxis::Output out = law.update(regulate(p, 0.0));
      max_abs_s = std::max(max_abs_s, std::abs(out.s));
      p.step(out.u, 0.0, kDt_s);
    }
    EXPECT_GE(t_reach, 0.0) << "never reached";
    EXPECT_LE(t_reach, kTimeSlack * bound);
    EXPECT_LT(max_abs_s, c.phi[0]);  // it stayed in the boundary layer around the surface
  }
}

TEST(Nftsm, StepResponseOfDefaultGains) {
  // docs/model.md §5: the default set settles a 0.2 rad step in ~0.3 s without overshoot.
  constexpr double kDt_s = 0.001;  // 1 kHz attitude loop
  constexpr double kStep_rad = 0.2;
  constexpr double kMaxOvershoot = 0.02;  // fraction of the step
  constexpr double kBand = 0.02;          // settling band, fraction of the step
  constexpr double kSettleBy_s = 0.35;    // "~0.3 s" with a margin for the 2 % band
  const NftsmAxis law(reference(), 0);
  Plant p{0.0, 0.0};
  double peak = 0.0, t_settle = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * kDt_s;
    if (std::abs(p.theta - kStep_rad) > kBand * kStep_rad) t_settle = t + kDt_s;
    peak = std::max(peak, p.theta);
    p.step(law.update(regulate(p, kStep_rad)).u, 0.0, kDt_s);
  }
  RecordProperty("settling_time_s", std::to_string(t_settle));
  RecordProperty("peak_rad", std::to_string(peak));
  EXPECT_LE(peak, kStep_rad * (1.0 + kMaxOvershoot));
  EXPECT_LE(t_settle, kSettleBy_s);
  EXPECT_GE(t_settle, 0.1);  // sanity: a physical response, not a jump
}

TEST(Nftsm, WithEsoRejectsConstantDisturbance) {
  // Closed loop with the observer in the loop: the disturbance torque (e.g. from cutting) is
  // estimated by z3 and cancelled; without it the law would hold a steady error.
  constexpr double kDt_s = 0.002;
  constexpr double kF_radps2 = 8.0;  // 6.4 N m on the pitch axis
  constexpr double kRef_rad = 0.1;
  constexpr double kTrackTol_rad = 2e-3;
  constexpr double kEstimateRelTol = 0.05;
  EsoConfig ec;
  ec.bandwidth_radps.setConstant(100.0);
  Eso eso(ec, 1, kB0);
  const NftsmAxis law(reference(), 0);
  Plant p{0.0, 0.0};
  eso.reset(0.0);
  double u = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const Eso::Output z = eso.update({p.theta, u}, kDt_s);
    u = law.update({z.angle_rad, z.rate_radps, kRef_rad, 0.0, 0.0, z.disturbance_radps2, kB0}).u;
    p.step(u, kF_radps2, kDt_s);
  }
  EXPECT_NEAR(p.theta, kRef_rad, kTrackTol_rad);
  EXPECT_NEAR(eso.state().disturbance_radps2, kF_radps2, kEstimateRelTol * kF_radps2);
}

}  // namespace
}  // namespace skyprune::control
