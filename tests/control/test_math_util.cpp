// Golden values and properties of the scalar helpers (docs/model.md §4, §5).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "control/math_util.h"

namespace skyprune::control {
namespace {

// Pure arithmetic on O(1) numbers: a few ulps.
constexpr double kExact = 1e-12;

TEST(MathUtil, SigIsSignedPower) {
  EXPECT_NEAR(sig(4.0, 0.5), 2.0, kExact);
  EXPECT_NEAR(sig(-4.0, 0.5), -2.0, kExact);
  EXPECT_NEAR(sig(-2.0, 2.0), -4.0, kExact);
  EXPECT_EQ(sig(0.0, 0.3), 0.0);
  EXPECT_EQ(sig(0.0, 0.0), 0.0);
}

TEST(MathUtil, SatClampsToUnitInterval) {
  EXPECT_EQ(sat(3.0), 1.0);
  EXPECT_EQ(sat(-3.0), -1.0);
  EXPECT_EQ(sat(0.25), 0.25);
}

TEST(MathUtil, FalValues) {
  const double delta = 0.01;
  // Outside the band: |e|^alpha sign(e).
  EXPECT_NEAR(fal(0.25, 0.5, delta), 0.5, kExact);
  EXPECT_NEAR(fal(-0.25, 0.5, delta), -0.5, kExact);
  // Inside: e / delta^(1 - alpha): slope 1/sqrt(0.01) = 10 for alpha = 0.5.
  EXPECT_NEAR(fal(0.005, 0.5, delta), 0.05, kExact);
  EXPECT_NEAR(fal(0.005, 0.25, delta), 0.005 / std::pow(delta, 0.75), kExact);
  // alpha = 1 is the identity.
  EXPECT_NEAR(fal(0.3, 1.0, delta), 0.3, kExact);
  EXPECT_NEAR(fal(0.003, 1.0, delta), 0.003, kExact);
}

TEST(MathUtil, FalContinuousAtDeltaAndOdd) {
  // Continuity: the jump across |e| = delta must vanish as the step shrinks; compare the values
  // one step either side with the slope bound of the steeper (inner) piece.
  constexpr double kStep = 1e-9;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> alpha_dist(0.05, 1.0), delta_dist(1e-3, 0.5);
  for (int trial = 0; trial < 200; ++trial) {
    const double alpha = alpha_dist(rng), delta = delta_dist(rng);
    SCOPED_TRACE(testing::Message() << "alpha = " << alpha << ", delta = " << delta);
    const double inner_slope = std::pow(delta, alpha - 1.0);
    const double jump = fal(delta + kStep, alpha, delta) - fal(delta - kStep, alpha, delta);
    EXPECT_LE(std::abs(jump), 2.0 * kStep * inner_slope * 1.01);
    EXPECT_NEAR(fal(delta, alpha, delta), std::pow(delta, alpha), kExact);
    for (double e : {0.3 * delta, delta, 2.0 * delta, 1.7}) {
      EXPECT_EQ(fal(-e, alpha, delta), -fal(e, alpha, delta)) << "e = " << e;
    }
  }
}

TEST(MathUtil, WrapAngleRange) {
  constexpr double kPi = std::numbers::pi;
  EXPECT_NEAR(wrapAngle(0.5), 0.5, kExact);
  EXPECT_NEAR(wrapAngle(2.0 * kPi + 0.5), 0.5, kExact);
  EXPECT_NEAR(wrapAngle(-2.0 * kPi - 0.5), -0.5, kExact);
  EXPECT_NEAR(wrapAngle(kPi), kPi, kExact);   // pi is inside (-pi, pi]
  EXPECT_NEAR(wrapAngle(-kPi), kPi, kExact);  // -pi maps to +pi
  EXPECT_NEAR(wrapAngle(3.0 * kPi), kPi, 1e-9);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> dist(-100.0, 100.0);
  for (int i = 0; i < 1000; ++i) {
    const double a = dist(rng);
    const double w = wrapAngle(a);
    SCOPED_TRACE(testing::Message() << "a = " << a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    // Same direction: differs by a whole number of turns.
    const double turns = (a - w) / (2.0 * kPi);
    EXPECT_NEAR(turns, std::round(turns), 1e-9);
  }
}

}  // namespace
}  // namespace skyprune::control
