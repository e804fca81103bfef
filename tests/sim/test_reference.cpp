// References and disturbance torques: values and analytic derivatives.
#include "sim/reference.h"

#include <gtest/gtest.h>

#include <cmath>

using skyprune::sim::AxisReference;
using skyprune::sim::evaluateReference;
using skyprune::sim::ReferenceType;

namespace {
// Central differences at h = 1e-5 s are accurate to ~h^2 * f''' plus rounding ~1e-16/h.
constexpr double kDerivativeTol = 1e-6;
}  // namespace

TEST(ReferenceTest, StepSwitchesAtItsTime) {
  AxisReference r;
  r.type = ReferenceType::Step;
  r.value_rad = 0.2;
  r.at_s = 1.0;
  EXPECT_DOUBLE_EQ(evaluateReference(r, 0.999).angle_rad, 0.0);
  EXPECT_DOUBLE_EQ(evaluateReference(r, 1.0).angle_rad, 0.2);
  EXPECT_DOUBLE_EQ(evaluateReference(r, 1.0).rate_radps, 0.0);
}

TEST(ReferenceTest, SineDerivativesMatchFiniteDifferencesThroughTheFadeIn) {
  AxisReference r;
  r.type = ReferenceType::Sine;
  r.amplitude_rad = 0.15;
  r.frequency_hz = 0.5;
  r.phase_rad = 0.3;
  r.fade_in_s = 1.0;
  const double h = 1e-5;
  for (double t : {0.1, 0.5, 0.9, 1.5, 3.7}) {
    SCOPED_TRACE(t);
    const auto a = evaluateReference(r, t - h), b = evaluateReference(r, t), c = evaluateReference(r, t + h);
    EXPECT_NEAR(b.rate_radps, (c.angle_rad - a.angle_rad) / (2 * h), kDerivativeTol);
    EXPECT_NEAR(b.accel_radps2, (c.rate_radps - a.rate_radps) / (2 * h), kDerivativeTol);
  }
  // Eased in: starts at rest.
  EXPECT_DOUBLE_EQ(evaluateReference(r, 0.0).angle_rad, 0.0);
  EXPECT_DOUBLE_EQ(evaluateReference(r, 0.0).rate_radps, 0.0);
}

TEST(ReferenceTest, DisturbanceStepsAndSinesAdd) {
  skyprune::sim::DisturbanceConfig d;
  d.torque_steps.push_back({1.0, 2.0, {1.0, 0.0, 0.0}});
  d.torque_sines.push_back({0.0, 1e9, {0.0, 2.0, 0.0}, 1.0, 0.0});
  EXPECT_DOUBLE_EQ(skyprune::sim::disturbanceTorque_B(d, 0.5).x(), 0.0);
  EXPECT_DOUBLE_EQ(skyprune::sim::disturbanceTorque_B(d, 1.5).x(), 1.0);
  EXPECT_DOUBLE_EQ(skyprune::sim::disturbanceTorque_B(d, 2.0).x(), 0.0);
  EXPECT_NEAR(skyprune::sim::disturbanceTorque_B(d, 0.25).y(), 2.0, 1e-12);
}
