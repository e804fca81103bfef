// Body drag and wind (aerodynamics.h): drag opposes the air-relative motion and dissipates, with
// the stated per-axis linear + quadratic law; the gust is a sinusoid about the mean.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <random>
#include <string>

#include "physics/aerodynamics.h"

using skyprune::physics::DragParams;
using skyprune::physics::dragForce_B;
using skyprune::physics::dragTorque_B;
using skyprune::physics::WindField;

// Closed-form products of O(1) numbers: a few ulps.
constexpr double kExact = 1e-12;

TEST(PhysicsDragTest, OpposesMotionWithLinearPlusQuadraticLaw) {
  const DragParams p;
  // Golden values along each axis: -(c1 v + c2 v |v|).
  EXPECT_NEAR(dragForce_B(p, {2.0, 0.0, 0.0}).x(), -(0.25 * 2.0 + 0.15 * 4.0), kExact);
  EXPECT_NEAR(dragForce_B(p, {0.0, -2.0, 0.0}).y(), +(0.25 * 2.0 + 0.15 * 4.0), kExact);
  EXPECT_NEAR(dragForce_B(p, {0.0, 0.0, 1.5}).z(), -(0.4 * 1.5 + 0.3 * 2.25), kExact);
  EXPECT_EQ(dragForce_B(p, Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero());
  // Always dissipative (F . v < 0), odd in v.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d v(u(rng), u(rng), u(rng));
    const Eigen::Vector3d w(u(rng), u(rng), u(rng));
    SCOPED_TRACE("v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()));
    EXPECT_LT(dragForce_B(p, v).dot(v), 0.0);
    EXPECT_LT((dragForce_B(p, -v) + dragForce_B(p, v)).norm(), kExact);
    EXPECT_LT(dragTorque_B(p, w).dot(w), 0.0);
  }
}

TEST(PhysicsDragTest, GustOscillatesAboutMeanAtItsFrequency) {
  WindField wind;
  wind.mean_W_mps = Eigen::Vector3d(2.0, -1.0, 0.0);
  wind.gust_amplitude_W_mps = Eigen::Vector3d(0.5, 0.0, 0.2);
  wind.gust_frequency_hz = 0.5;
  EXPECT_LT((wind.at(0.0) - wind.mean_W_mps).norm(), kExact);
  EXPECT_LT((wind.at(0.5) - (wind.mean_W_mps + wind.gust_amplitude_W_mps)).norm(), kExact);  // quarter period
  EXPECT_LT((wind.at(1.5) - (wind.mean_W_mps - wind.gust_amplitude_W_mps)).norm(), kExact);
  EXPECT_LT((wind.at(3.7) - wind.at(5.7)).norm(), kExact);  // period 2 s
}
