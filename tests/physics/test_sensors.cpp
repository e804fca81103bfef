// Sensors (sensors.h): seeded and repeatable, the configured noise statistics, sample-and-hold at
// their own rate on the physics tick clock.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "physics/sensors.h"

using skyprune::physics::AttitudeSensor;
using skyprune::physics::AttitudeSensorParams;
using skyprune::physics::BodyState;
using skyprune::physics::Gyro;
using skyprune::physics::GyroParams;
using skyprune::physics::PositionSensor;
using skyprune::physics::PositionSensorParams;
using skyprune::physics::SampleClock;

constexpr double kPhysicsRate_hz = 1000.0;
// Sample standard deviation from n draws has a relative standard error of 1/sqrt(2n): 0.5 % at
// n = 20000, so 5 % is a 10-sigma band (never flaky, still catches a wrong scale or a missing sqrt).
constexpr double kNoiseStdRelTol = 0.05;
constexpr int kNoiseSamples = 20000;

// A smooth truth trajectory so that sensors see something that changes every tick.
static Eigen::Vector3d truthRate(std::int64_t tick) {
  const double t = static_cast<double>(tick) / kPhysicsRate_hz;
  return {0.3 * std::sin(2.0 * t), -0.2 + 0.1 * t, 0.5 * std::cos(t)};
}
static Eigen::Quaterniond truthAttitude(std::int64_t tick) {
  const double t = static_cast<double>(tick) / kPhysicsRate_hz;
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.8 * t, Eigen::Vector3d(0.2, -0.4, 1.0).normalized()));
}
static BodyState truthBody(std::int64_t tick) {
  const double t = static_cast<double>(tick) / kPhysicsRate_hz;
  BodyState s;
  s.p_WB_m = Eigen::Vector3d(std::sin(t), 2.0 * t, 3.0);
  s.v_WB_W_mps = Eigen::Vector3d(std::cos(t), 2.0, 0.0);
  s.q_WB = truthAttitude(tick);
  s.w_WB_B_radps = truthRate(tick);
  return s;
}

static std::vector<double> gyroSequence(std::uint64_t seed, int ticks) {
  Gyro gyro(GyroParams{}, kPhysicsRate_hz, seed);
  std::vector<double> out;
  for (std::int64_t k = 0; k < ticks; ++k) {
    const Eigen::Vector3d r = gyro.sample(k, truthRate(k));
    out.insert(out.end(), {r.x(), r.y(), r.z()});
  }
  return out;
}
static std::vector<double> attitudeSequence(std::uint64_t seed, int ticks) {
  AttitudeSensor sensor(AttitudeSensorParams{}, kPhysicsRate_hz, seed);
  std::vector<double> out;
  for (std::int64_t k = 0; k < ticks; ++k) {
    const Eigen::Quaterniond q = sensor.sample(k, truthAttitude(k));
    out.insert(out.end(), {q.w(), q.x(), q.y(), q.z()});
  }
  return out;
}
static std::vector<double> positionSequence(std::uint64_t seed, int ticks) {
  PositionSensor sensor(PositionSensorParams{}, kPhysicsRate_hz, seed);
  std::vector<double> out;
  for (std::int64_t k = 0; k < ticks; ++k) {
    const PositionSensor::Reading r = sensor.sample(k, truthBody(k));
    out.insert(out.end(), {r.p_WB_m.x(), r.p_WB_m.y(), r.p_WB_m.z(), r.v_WB_W_mps.x(), r.v_WB_W_mps.y(), r.v_WB_W_mps.z()});
  }
  return out;
}

// Same seed, same bits (style.md point 8); another seed, another sequence.
TEST(SensorTest, SameSeedRepeatsBitForBitOtherSeedDiffers) {
  constexpr int kTicks = 1000;
  for (const std::uint64_t seed : {1ull, 42ull, 0xdeadbeefull}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(gyroSequence(seed, kTicks), gyroSequence(seed, kTicks));
    EXPECT_EQ(attitudeSequence(seed, kTicks), attitudeSequence(seed, kTicks));
    EXPECT_EQ(positionSequence(seed, kTicks), positionSequence(seed, kTicks));
    EXPECT_NE(gyroSequence(seed, kTicks), gyroSequence(seed + 1, kTicks));
    EXPECT_NE(attitudeSequence(seed, kTicks), attitudeSequence(seed + 1, kTicks));
    EXPECT_NE(positionSequence(seed, kTicks), positionSequence(seed + 1, kTicks));
  }
  // Different seeds give different biases too (a per-run constant drawn from the seed).
  EXPECT_NE(Gyro(GyroParams{}, kPhysicsRate_hz, 1).bias(), Gyro(GyroParams{}, kPhysicsRate_hz, 2).bias());
}

// Reading minus truth minus bias is zero-mean white noise of the configured std on each axis.
TEST(SensorTest, GyroNoiseHasConfiguredStd) {
  GyroParams p;
  p.noise_std_radps = 0.002;
  Gyro gyro(p, kPhysicsRate_hz, 12345);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  double lag1 = 0.0;  // lag-1 correlation of the x noise: white noise has none
  double prev = 0.0;
  for (std::int64_t k = 0; k < kNoiseSamples; ++k) {
    const Eigen::Vector3d n = gyro.sample(k, truthRate(k)) - truthRate(k) - gyro.bias();
    sum += n;
    sum2 += n.cwiseProduct(n);
    if (k > 0) lag1 += n.x() * prev;
    prev = n.x();
  }
  const double N = kNoiseSamples;
  const Eigen::Vector3d mean = sum / N;
  const Eigen::Vector3d std = (sum2 / N - mean.cwiseProduct(mean)).cwiseSqrt();
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE("axis " + std::to_string(i));
    EXPECT_NEAR(std[i], p.noise_std_radps, kNoiseStdRelTol * p.noise_std_radps);
    EXPECT_LT(std::abs(mean[i]), 5.0 * p.noise_std_radps / std::sqrt(N));  // 5 sigma of the mean
  }
  EXPECT_LT(std::abs(lag1 / (N - 1.0)) / (p.noise_std_radps * p.noise_std_radps), 5.0 / std::sqrt(N));
}

// The bias is a per-run constant N(0, bias_std) per axis: over many seeds its spread is bias_std.
TEST(SensorTest, GyroBiasAcrossSeedsHasConfiguredStd) {
  GyroParams p;
  p.bias_std_radps = 0.001;
  constexpr int kSeeds = 3000;  // 9000 axis draws: 0.75 % standard error of the std
  double sum = 0.0, sum2 = 0.0;
  for (int s = 0; s < kSeeds; ++s) {
    Gyro gyro(p, kPhysicsRate_hz, static_cast<std::uint64_t>(s));
    // Constant over the run.
    const Eigen::Vector3d b = gyro.bias();
    (void)gyro.sample(0, Eigen::Vector3d::Zero());
    (void)gyro.sample(1, Eigen::Vector3d::Zero());
    ASSERT_EQ(gyro.bias(), b);
    for (int i = 0; i < 3; ++i) {
      sum += b[i];
      sum2 += b[i] * b[i];
    }
  }
  const double N = 3.0 * kSeeds;
  const double mean = sum / N;
  EXPECT_NEAR(std::sqrt(sum2 / N - mean * mean), p.bias_std_radps, kNoiseStdRelTol * p.bias_std_radps);
  EXPECT_LT(std::abs(mean), 5.0 * p.bias_std_radps / std::sqrt(N));
}

// At 250 Hz on a 1 kHz tick the attitude reading is taken on ticks 0, 4, 8, ... and held between:
// it changes exactly every 4th tick even though the truth changes every tick.
TEST(SensorTest, AttitudeHeldBetweenSamplesAt250Hz) {
  AttitudeSensorParams p;
  p.rate_hz = 250.0;
  AttitudeSensor sensor(p, kPhysicsRate_hz, 3);
  Eigen::Quaterniond prev = sensor.sample(0, truthAttitude(0));
  for (std::int64_t k = 1; k < 2000; ++k) {
    const Eigen::Quaterniond q = sensor.sample(k, truthAttitude(k));
    const bool changed = q.coeffs() != prev.coeffs();
    SCOPED_TRACE("tick " + std::to_string(k));
    EXPECT_EQ(changed, k % 4 == 0);
    // The reading is the truth at the last sample tick, turned by the noise (0.5 mrad std): within
    // 6 sigma of 3 axes.
    const std::int64_t sampled = k - k % 4;
    EXPECT_LT(q.angularDistance(truthAttitude(sampled)), 6.0 * std::sqrt(3.0) * p.noise_std_rad);
    prev = q;
  }
}

// Gyro and position sensor hold the same way at their rates (1 kHz: every tick; 50 Hz: every 20th).
TEST(SensorTest, PositionHeldBetweenSamplesAt50Hz) {
  PositionSensor sensor(PositionSensorParams{}, kPhysicsRate_hz, 5);
  PositionSensor::Reading prev = sensor.sample(0, truthBody(0));
  for (std::int64_t k = 1; k < 1000; ++k) {
    const PositionSensor::Reading r = sensor.sample(k, truthBody(k));
    SCOPED_TRACE("tick " + std::to_string(k));
    EXPECT_EQ(r.p_WB_m != prev.p_WB_m, k % 20 == 0);
    prev = r;
  }
  Gyro gyro(GyroParams{}, kPhysicsRate_hz, 5);
  Eigen::Vector3d gprev = gyro.sample(0, truthRate(0));
  for (std::int64_t k = 1; k < 100; ++k) {
    const Eigen::Vector3d g = gyro.sample(k, truthRate(k));
    EXPECT_NE(g, gprev) << "tick " << k;
    gprev = g;
  }
}

TEST(SensorTest, SampleClockDuePattern) {
  // Rate = physics rate / 4: due on every 4th tick from tick 0.
  const SampleClock quarter(kPhysicsRate_hz / 4.0, kPhysicsRate_hz);
  for (std::int64_t k = 0; k < 100000; ++k) {
    ASSERT_EQ(quarter.due(k), k % 4 == 0) << "tick " << k;
  }
  // Equal to or faster than physics: every tick.
  for (const double rate : {kPhysicsRate_hz, 2.5 * kPhysicsRate_hz}) {
    const SampleClock c(rate, kPhysicsRate_hz);
    for (std::int64_t k = 0; k < 1000; ++k) ASSERT_TRUE(c.due(k)) << "rate " << rate << " tick " << k;
  }
  // Rates that do not divide the physics rate: the right number of samples per second, no drift
  // over a long run, and gaps of floor or ceil of the ratio.
  for (const double rate : {300.0, 333.0, 400.0, 50.0, 7.0}) {
    SCOPED_TRACE("rate " + std::to_string(rate));
    const SampleClock c(rate, kPhysicsRate_hz);
    const double period = kPhysicsRate_hz / rate;
    constexpr std::int64_t kSeconds = 100;
    std::int64_t count = 0, last = -1;
    for (std::int64_t k = 0; k < kSeconds * 1000; ++k) {
      if (!c.due(k)) continue;
      ++count;
      if (last >= 0) {
        const auto gap = static_cast<double>(k - last);
        EXPECT_GE(gap, std::floor(period));
        EXPECT_LE(gap, std::ceil(period));
      }
      last = k;
    }
    EXPECT_EQ(count, static_cast<std::int64_t>(std::llround(rate * kSeconds)));
  }
}
