// PX4-style cascade (docs/model.md §6): attitude P along the error axis with its gains, tilt priority,
// convergence from many attitudes; rate PID terms and integrator anti-windup.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "control/px4_pid.h"

namespace skyprune::control {
namespace {

// Quaternion and gain arithmetic on O(1) numbers.
constexpr double kExact = 1e-12;

Eigen::Quaterniond axisAngle(double angle, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
}

// Uniform on the unit quaternions (normalised 4-D Gaussian), from a seeded engine.
Eigen::Quaterniond randomAttitude(std::mt19937& rng) {
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::Quaterniond q(nd(rng), nd(rng), nd(rng), nd(rng));
  return q.normalized();
}

TEST(Px4AttitudeP, RollErrorGivesRollRateWithGain) {
  const Px4PidConfig c;
  const Px4AttitudeP att(c);
  const double err = 0.1;
  const Eigen::Vector3d w = att.update(Eigen::Quaterniond::Identity(), axisAngle(err, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(w.x(), c.attitude_p.x() * 2.0 * std::sin(err / 2.0), kExact);
  EXPECT_NEAR(w.y(), 0.0, kExact);
  EXPECT_NEAR(w.z(), 0.0, kExact);
}

TEST(Px4AttitudeP, TiltErrorAboutAnyHorizontalAxisIsAlongThatAxis) {
  const Px4PidConfig c;  // equal roll and pitch gains
  const Px4AttitudeP att(c);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ang(-std::numbers::pi, std::numbers::pi), mag(0.01, 0.5);
  for (int i = 0; i < 100; ++i) {
    const double dir = ang(rng), err = mag(rng), yaw = ang(rng);
    const Eigen::Vector3d axis_B(std::cos(dir), std::sin(dir), 0.0);
    const Eigen::Quaterniond q = axisAngle(yaw, Eigen::Vector3d::UnitZ());
    const Eigen::Quaterniond q_ref = q * axisAngle(err, axis_B);  // rotation about a body axis
    SCOPED_TRACE(testing::Message() << "dir = " << dir << ", err = " << err << ", yaw = " << yaw);
    const Eigen::Vector3d w = att.update(q, q_ref);
    const Eigen::Vector3d expected = c.attitude_p.x() * 2.0 * std::sin(err / 2.0) * axis_B;
    EXPECT_LE((w - expected).norm(), 1e-9);
  }
}

TEST(Px4AttitudeP, YawErrorUsesYawGain) {
  // Small yaw error: the 1/yaw_weight compensation restores the nominal gain,
  // w_z = (P_yaw / yaw_weight) 2 sin(yaw_weight psi / 2) ~ P_yaw psi.
  const Px4PidConfig c;
  const Px4AttitudeP att(c);
  const double psi = 0.3;
  const Eigen::Vector3d w = att.update(Eigen::Quaterniond::Identity(), axisAngle(psi, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(w.z(), c.attitude_p.z() / c.yaw_weight * 2.0 * std::sin(c.yaw_weight * psi / 2.0), kExact);
  EXPECT_NEAR(w.x(), 0.0, kExact);
  EXPECT_NEAR(w.y(), 0.0, kExact);
  EXPECT_NEAR(w.z(), c.attitude_p.z() * psi, 0.01 * c.attitude_p.z() * psi);
}

TEST(Px4AttitudeP, RateSetpointIsLimited) {
  const Px4PidConfig c;
  const Px4AttitudeP att(c);
  const Eigen::Vector3d w = att.update(Eigen::Quaterniond::Identity(), axisAngle(2.5, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(w.y(), c.rate_max_radps.y(), kExact);
}

TEST(Px4AttitudeP, ConvergesFromManyAttitudes) {
  // Kinematic closed loop q_dot = 1/2 q (0, w) with w = rate setpoint (PX4 AttitudeControlTest).
  constexpr double kDt_s = 0.002;
  constexpr double kAngleTol_rad = 1e-3;
  const Px4AttitudeP att{Px4PidConfig{}};
  std::mt19937 rng(99);
  for (int trial = 0; trial < 30; ++trial) {
    Eigen::Quaterniond q = randomAttitude(rng);
    const Eigen::Quaterniond q_ref = randomAttitude(rng);
    SCOPED_TRACE(testing::Message() << "trial " << trial << ": q = " << q.coeffs().transpose()
                                    << ", q_ref = " << q_ref.coeffs().transpose());
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Vector3d w = att.update(q, q_ref);
      q = q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * kDt_s, w.norm() > 0 ? w.normalized() : Eigen::Vector3d::UnitX()));
      q.normalize();
    }
    EXPECT_LE(q.angularDistance(q_ref), kAngleTol_rad);
  }
}

TEST(Px4AttitudeP, TiltIsCorrectedBeforeYaw) {
  // With a combined tilt and yaw error, the rate setpoint's tilt component is what a pure tilt
  // error would give, up to the small coupling of the weighted yaw part.
  const Px4PidConfig c;
  const Px4AttitudeP att(c);
  const Eigen::Quaterniond q_ref = axisAngle(1.0, Eigen::Vector3d::UnitZ()) * axisAngle(0.3, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d w = att.update(Eigen::Quaterniond::Identity(), q_ref);
  const Eigen::Vector3d w_full_p = c.attitude_p.cwiseProduct(2.0 * q_ref.vec());  // no priority
  const double tilt_rate = w.head<2>().norm();
  EXPECT_GT(tilt_rate, 0.9 * c.attitude_p.x() * 2.0 * std::sin(0.15));
  EXPECT_LT(std::abs(w.z()), std::abs(w_full_p.z() / c.yaw_weight));
}

TEST(Px4RatePid, ProportionalAndFeedForwardInNewtonMetres) {
  constexpr double kTol = 1e-12;
  Px4PidConfig c;
  c.rate_ff = Eigen::Vector3d(0.1, 0.0, 0.05);
  const Eigen::Vector3d authority(20.0, 25.0, 4.0);
  Px4RatePid pid(c, authority);
  const Eigen::Vector3d rate(0.1, -0.2, 0.0), sp(0.5, 0.3, -1.0);
  const Eigen::Vector3d tau = pid.update({rate, sp, Eigen::Vector3d::Zero()}, 0.0025);
  const Eigen::Vector3d expected =
      (c.rate_p.cwiseProduct(sp - rate) + c.rate_ff.cwiseProduct(sp)).cwiseProduct(authority);
  EXPECT_LE((tau - expected).cwiseAbs().maxCoeff(), kTol);
}

TEST(Px4RatePid, IntegratorFreezesInSaturatedDirection) {
  constexpr double kDt_s = 0.0025;
  const Px4PidConfig c;
  Px4RatePid pid(c, Eigen::Vector3d(20.0, 20.0, 4.0));
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const Eigen::Vector3d sp(0.5, -0.5, 0.5);
  // Roll saturated positive, pitch saturated negative, yaw free.
  const Eigen::Vector3d unallocated(3.0, -2.0, 0.0);
  for (int k = 0; k < 100; ++k) pid.update({zero, sp, unallocated}, kDt_s);
  EXPECT_EQ(pid.integrator().x(), 0.0);  // positive error into positive saturation: frozen
  EXPECT_EQ(pid.integrator().y(), 0.0);  // negative error into negative saturation: frozen
  EXPECT_GT(pid.integrator().z(), 0.0);  // free axis integrates
  // The opposite error unwinds even while saturated.
  for (int k = 0; k < 10; ++k) pid.update({zero, -sp, unallocated}, kDt_s);
  EXPECT_LT(pid.integrator().x(), 0.0);
  EXPECT_GT(pid.integrator().y(), 0.0);
  // Round-off of the allocator is not saturation.
  pid.reset();
  pid.update({zero, sp, Eigen::Vector3d::Constant(1e-14)}, kDt_s);
  EXPECT_GT(pid.integrator().x(), 0.0);
}

TEST(Px4RatePid, IntegratorIsLimited) {
  const Px4PidConfig c;
  Px4RatePid pid(c, Eigen::Vector3d::Ones());
  for (int k = 0; k < 10000; ++k)
    pid.update({Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(1.0), Eigen::Vector3d::Zero()}, 0.01);
  EXPECT_LE((pid.integrator() - c.integrator_limit).cwiseAbs().maxCoeff(), kExact);
}

TEST(Px4RatePid, DerivativeDampsMeasuredAcceleration) {
  // A constant angular acceleration: the filtered derivative converges to it and the D torque
  // opposes it; a setpoint step alone gives no D kick.
  constexpr double kDt_s = 0.001;
  constexpr double kAccel_radps2 = 2.0;
  constexpr double kTol = 1e-6;
  Px4PidConfig c;
  c.rate_p.setZero();
  c.rate_i.setZero();
  Px4RatePid pid(c, Eigen::Vector3d::Ones());
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d rate = Eigen::Vector3d::Constant(kAccel_radps2 * k * kDt_s);
    tau = pid.update({rate, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, kDt_s);
  }
  EXPECT_NEAR(pid.filteredRateDerivative().x(), kAccel_radps2, kTol);
  EXPECT_NEAR(tau.x(), -c.rate_d.x() * kAccel_radps2, kTol);
  pid.reset();
  pid.update({Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, kDt_s);
  const Eigen::Vector3d kick =
      pid.update({Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(5.0), Eigen::Vector3d::Zero()}, kDt_s);
  EXPECT_EQ(kick.x(), 0.0);
}

TEST(Px4PidConfig, ValidateNamesKeyAndValue) {
  Px4PidConfig c;
  c.rate_max_radps.y() = 0.0;
  try {
    c.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "pid.rate_max_radps[1] = 0: expected a number > 0.0");
  }
  Px4PidConfig w;
  w.yaw_weight = 0.0;
  EXPECT_THROW(Px4AttitudeP{w}, std::invalid_argument);
  EXPECT_THROW(Px4RatePid(Px4PidConfig{}, Eigen::Vector3d(1.0, 0.0, 1.0)), std::invalid_argument);
}

}  // namespace
}  // namespace skyprune::control
