// Outer position loop (docs/model.md §5 last bullet): hover thrust, tilt sign conventions (FLU body,
// z-up world, ZYX), limits, altitude-only mode, closed loop on a point mass.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "control/position_loop.h"

namespace skyprune::control {
namespace {

constexpr double kTol = 1e-12;  // closed-form arithmetic on O(1..100) numbers
constexpr double kDt_s = 0.01;

PositionLoop::Input hoverInput() {
  PositionLoop::Input in;
  in.p_W_m = in.p_ref_W_m = Eigen::Vector3d(1.0, 2.0, 3.0);
  in.v_W_mps = in.v_ref_W_mps = in.a_ref_W_mps2 = Eigen::Vector3d::Zero();
  in.yaw_ref_rad = 0.0;
  in.roll_rad = in.pitch_rad = 0.0;
  in.hold_xy = true;
  return in;
}

TEST(PositionLoop, HoverCollectiveIsWeight) {
  const PositionLoopConfig c;
  PositionLoop loop(c);
  const PositionLoop::Output out = loop.update(hoverInput(), kDt_s);
  EXPECT_NEAR(out.collective_N, c.mass_kg * c.gravity_mps2, kTol);
  EXPECT_NEAR(out.roll_ref_rad, 0.0, kTol);
  EXPECT_NEAR(out.pitch_ref_rad, 0.0, kTol);
  EXPECT_NEAR(out.accel_cmd_W_mps2.norm(), 0.0, kTol);
}

TEST(PositionLoop, TiltCompensatedCollective) {
  const PositionLoopConfig c;
  PositionLoop loop(c);
  PositionLoop::Input in = hoverInput();
  in.roll_rad = 0.2;
  in.pitch_rad = -0.1;
  const PositionLoop::Output out = loop.update(in, kDt_s);
  EXPECT_NEAR(out.collective_N, c.mass_kg * c.gravity_mps2 / (std::cos(0.2) * std::cos(0.1)), 1e-9);
}

TEST(PositionLoop, TiltSignConventions) {
  const PositionLoopConfig c;
  // Forward (+x_W at yaw 0) acceleration: positive pitch; +y_W: negative roll.
  {
    PositionLoop loop(c);
    PositionLoop::Input in = hoverInput();
    in.a_ref_W_mps2 = Eigen::Vector3d(1.0, 0.0, 0.0);
    const PositionLoop::Output out = loop.update(in, kDt_s);
    EXPECT_NEAR(out.pitch_ref_rad, std::atan2(1.0, c.gravity_mps2), kTol);
    EXPECT_NEAR(out.roll_ref_rad, 0.0, kTol);
  }
  {
    PositionLoop loop(c);
    PositionLoop::Input in = hoverInput();
    in.a_ref_W_mps2 = Eigen::Vector3d(0.0, 1.0, 0.0);
    const PositionLoop::Output out = loop.update(in, kDt_s);
    EXPECT_LT(out.roll_ref_rad, 0.0);
    EXPECT_NEAR(out.pitch_ref_rad, 0.0, kTol);
  }
  // Facing +y_W (yaw 90 deg), +y_W acceleration is forward: positive pitch.
  {
    PositionLoop loop(c);
    PositionLoop::Input in = hoverInput();
    in.yaw_ref_rad = 0.5 * std::numbers::pi;
    in.a_ref_W_mps2 = Eigen::Vector3d(0.0, 1.0, 0.0);
    const PositionLoop::Output out = loop.update(in, kDt_s);
    EXPECT_GT(out.pitch_ref_rad, 0.0);
    EXPECT_NEAR(out.roll_ref_rad, 0.0, kTol);
  }
  // And the angles reproduce the commanded direction through R_WB = Rz Ry Rx.
  {
    PositionLoop loop(c);
    PositionLoop::Input in = hoverInput();
    in.yaw_ref_rad = 0.7;
    in.a_ref_W_mps2 = Eigen::Vector3d(0.8, -1.1, 0.5);
    const PositionLoop::Output out = loop.update(in, kDt_s);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(out.yaw_ref_rad, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(out.pitch_ref_rad, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(out.roll_ref_rad, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector3d thrust_dir = R.col(2);
    const Eigen::Vector3d wanted = (in.a_ref_W_mps2 + c.gravity_mps2 * Eigen::Vector3d::UnitZ()).normalized();
    EXPECT_LE((thrust_dir - wanted).norm(), 1e-12);
  }
}

TEST(PositionLoop, TiltAndAccelerationLimits) {
  const PositionLoopConfig c;
  PositionLoop loop(c);
  PositionLoop::Input in = hoverInput();
  in.a_ref_W_mps2 = Eigen::Vector3d(30.0, -30.0, 30.0);
  const PositionLoop::Output out = loop.update(in, kDt_s);
  EXPECT_LE(std::abs(out.roll_ref_rad), c.max_tilt_rad + kTol);
  EXPECT_LE(std::abs(out.pitch_ref_rad), c.max_tilt_rad + kTol);
  EXPECT_NEAR(out.accel_cmd_W_mps2.z(), c.max_accel_z_mps2, kTol);
  // Combined tilt of the commanded thrust axis within the limit.
  const double tilt = std::atan2(out.accel_cmd_W_mps2.head<2>().norm(), c.gravity_mps2 + out.accel_cmd_W_mps2.z());
  EXPECT_LE(tilt, c.max_tilt_rad + 1e-12);
}

TEST(PositionLoop, AltitudeOnlyMode) {
  const PositionLoopConfig c;
  PositionLoop loop(c);
  PositionLoop::Input in = hoverInput();
  in.hold_xy = false;
  in.p_ref_W_m += Eigen::Vector3d(5.0, 5.0, 0.5);  // xy error ignored, z error acted on
  const PositionLoop::Output out = loop.update(in, kDt_s);
  EXPECT_EQ(out.roll_ref_rad, 0.0);
  EXPECT_EQ(out.pitch_ref_rad, 0.0);
  EXPECT_EQ(out.accel_cmd_W_mps2.x(), 0.0);
  EXPECT_EQ(out.accel_cmd_W_mps2.y(), 0.0);
  EXPECT_GT(out.collective_N, c.mass_kg * c.gravity_mps2);
  EXPECT_EQ(loop.velocityIntegral().x(), 0.0);
}

TEST(PositionLoop, ClosedLoopOnPointMassReachesTarget) {
  // Perfect attitude tracking: the commanded angles and collective act on a point mass.
  constexpr double kPosTol_m = 0.02;  // 15 s is many closed-loop time constants (~1 s)
  constexpr double kVelTol_mps = 0.05;
  const PositionLoopConfig c;
  PositionLoop loop(c);
  Eigen::Vector3d p(0.0, 0.0, 1.0), v = Eigen::Vector3d::Zero();
  const Eigen::Vector3d target(2.0, -1.0, 2.5);
  const Eigen::Vector3d wind_accel(0.3, 0.0, -0.5);  // a constant push the integrator must absorb
  double roll = 0.0, pitch = 0.0;
  for (int k = 0; k < 1500; ++k) {
    PositionLoop::Input in = hoverInput();
    in.roll_rad = roll;
    in.pitch_rad = pitch;
    in.p_W_m = p;
    in.v_W_mps = v;
    in.p_ref_W_m = target;
    in.yaw_ref_rad = 0.3;
    const PositionLoop::Output out = loop.update(in, kDt_s);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(out.yaw_ref_rad, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(out.pitch_ref_rad, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(out.roll_ref_rad, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector3d a = R.col(2) * out.collective_N / c.mass_kg -
                              c.gravity_mps2 * Eigen::Vector3d::UnitZ() + wind_accel;
    v += a * kDt_s;
    p += v * kDt_s;
    roll = out.roll_ref_rad;  // perfect inner loop: the attitude is the reference
    pitch = out.pitch_ref_rad;
  }
  EXPECT_LE((p - target).norm(), kPosTol_m);
  EXPECT_LE(v.norm(), kVelTol_mps);
}

TEST(PositionLoopConfig, ValidateNamesKeyAndValue) {
  PositionLoopConfig c;
  c.max_tilt_rad = 2.0;
  try {
    c.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "position_loop.max_tilt_rad = 2: expected 0 < max_tilt_rad < pi/2");
  }
  PositionLoopConfig n;
  n.vel_i.z() = -1.0;
  EXPECT_THROW(PositionLoop{n}, std::invalid_argument);
}

}  // namespace
}  // namespace skyprune::control
