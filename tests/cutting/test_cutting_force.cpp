// Cutting force (docs/model.md §8): power at the operating point (a units check), the force identities,
// and the force cap of a slow or stopped blade.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "cutting/cutting_force.h"
#include "cutting/kerf_geometry.h"
#include "cutting/saw_motor.h"

namespace skyprune::cutting {
namespace {

constexpr double kD = 0.045;      // m, the paper's largest branch
constexpr double kFeed = 0.03;    // m/s, the paper's feed
const double kNoLoad_radps = SawMotorConfig{}.noLoadSpeed_radps();

TEST(CuttingForces, PowerAtOperatingPointIsOfTheMotorsOrder) {
  // docs/model.md: K ~ 0.25 J/mm^3 gives Pc ~ 0.25e9 * 2e-3 * 0.045 * 0.03 ~ 675 W at mid-depth, the order
  // of the 0.63 kW the 30 A motor gives. At full speed the chip is 8.4 um, K = 0.305 J/mm^3 and the
  // exact chord 44.5 mm, so Pc ~ 815 W. A units slip (J/mm^3 read as J/m^3, or mm chips read as m)
  // moves it by 1000x or ~30x: a factor-2 band around 0.63 kW catches either.
  constexpr double kMotorPower_W = 630.0;
  constexpr double kOrderFactor = 2.0;
  const CuttingForces f = cuttingForces({}, {}, {0.5 * kD, kD, kFeed, kNoLoad_radps});
  EXPECT_GT(f.power_W, kMotorPower_W / kOrderFactor);
  EXPECT_LT(f.power_W, kMotorPower_W * kOrderFactor);
  // Pc = K V0 exactly when the chip is not capped.
  const double v0 = removalRate_m3ps(2.0e-3, f.width_m, kFeed);
  EXPECT_NEAR(f.power_W, f.specific_energy_Jpm3 * v0, 1e-9 * f.power_W);
  EXPECT_NEAR(f.removal_rate_m3ps, v0, 1e-12 * v0);
  EXPECT_FALSE(f.chip_capped);
}

TEST(CuttingForces, ForceIdentitiesOnSeededSweep) {
  // Fx = Pc / v, Fy = ratio Fx, load = Fx R, for uncapped chips: feeds to 10 cm/s at >= 400 rad/s
  // give h <= 65 um, below the 0.2 mm gullet cap.
  constexpr double kRelTol = 1e-12;
  const SawGeometry g;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> dia(0.01, 0.08), frac(0.01, 0.99), feed(0.001, 0.1),
      speed(400.0, 1000.0), ratio(0.0, 1.0);
  for (int k = 0; k < 300; ++k) {
    const CutState s{0.0, dia(rng), feed(rng), speed(rng)};
    const CutState st{frac(rng) * s.diameter_m, s.diameter_m, s.feed_speed_mps, s.blade_speed_radps};
    const double fr = ratio(rng);
    std::ostringstream in;
    in << "depth=" << st.depth_m << " D=" << st.diameter_m << " u=" << st.feed_speed_mps
       << " omega=" << st.blade_speed_radps << " ratio=" << fr;
    SCOPED_TRACE(in.str());
    const CuttingForces f = cuttingForces(g, {}, st, fr);
    ASSERT_FALSE(f.chip_capped);
    const double v = st.blade_speed_radps * g.blade_radius_m;
    EXPECT_NEAR(f.main_force_N, f.power_W / v, kRelTol * f.main_force_N);
    EXPECT_NEAR(f.power_W, f.specific_energy_Jpm3 * g.kerf_m * f.width_m * st.feed_speed_mps,
                kRelTol * f.power_W);
    EXPECT_DOUBLE_EQ(f.feed_force_N, fr * f.main_force_N);
    EXPECT_DOUBLE_EQ(f.motor_load_Nm, f.main_force_N * g.blade_radius_m);
    EXPECT_DOUBLE_EQ(f.width_m, commonChord_m(g.blade_radius_m, 0.5 * st.diameter_m,
                                              g.blade_radius_m + 0.5 * st.diameter_m - st.depth_m));
    EXPECT_GT(f.main_force_N, 0.0);
  }
}

TEST(CuttingForces, SlowBladeForceIsCappedAndContinuous) {
  // Below the floor rim speed v_floor = 2 pi R u / (z h_g) the chip is held at the gullet capacity
  // and Fx at K(h_g) b h_g z w / (2 pi R); above it Fx ~ 1/sqrt(v). Fx is continuous at the floor,
  // never decreases as the blade slows, stays finite at zero speed, and the power taken from a
  // stopped blade is zero.
  const SawGeometry g;
  const double v_floor = 2.0 * std::numbers::pi * g.blade_radius_m * kFeed / (g.teeth * g.gullet_chip_m);
  const double w_floor = v_floor / g.blade_radius_m;
  const CuttingForces stopped = cuttingForces(g, {}, {0.5 * kD, kD, kFeed, 0.0});
  EXPECT_TRUE(stopped.chip_capped);
  EXPECT_TRUE(std::isfinite(stopped.main_force_N));
  EXPECT_EQ(stopped.power_W, 0.0);
  const double k_g = specificEnergy_Jpm3({}, g.gullet_chip_m);
  const double f_max = k_g * g.kerf_m * g.gullet_chip_m * g.teeth * stopped.width_m /
                       (2.0 * std::numbers::pi * g.blade_radius_m);
  EXPECT_NEAR(stopped.main_force_N, f_max, 1e-12 * f_max);
  // Physical size: ~57 N on a 44.5 mm chord, i.e. ~4.3 N m, several times the 30 A motor torque, so a
  // stopped blade under feed cannot restart.
  EXPECT_GT(stopped.motor_load_Nm, 30.0 * SawMotorConfig{}.torqueConstant_NmpA());

  double prev = 0.0;
  for (double omega = 1.5 * kNoLoad_radps; omega >= 0.0; omega -= 1.0) {
    SCOPED_TRACE(omega);
    const CuttingForces f = cuttingForces(g, {}, {0.5 * kD, kD, kFeed, omega});
    EXPECT_GE(f.main_force_N, prev * (1.0 - 1e-12));
    EXPECT_LE(f.main_force_N, f_max * (1.0 + 1e-12));
    EXPECT_EQ(f.chip_capped, omega < w_floor);
    prev = f.main_force_N;
  }
  const CuttingForces just_above = cuttingForces(g, {}, {0.5 * kD, kD, kFeed, w_floor * (1 + 1e-9)});
  EXPECT_NEAR(just_above.main_force_N, f_max, 1e-6 * f_max);
}

TEST(CuttingForces, NothingEngagedNoForce) {
  for (const CutState& s : {CutState{0.0, kD, kFeed, kNoLoad_radps},  // at the surface
                            CutState{kD, kD, kFeed, kNoLoad_radps},   // through
                            CutState{0.5 * kD, kD, 0.0, kNoLoad_radps},    // no feed
                            CutState{0.5 * kD, kD, -0.01, kNoLoad_radps},  // backing out
                            CutState{0.5 * kD, kD, 0.0, 0.0}}) {
    const CuttingForces f = cuttingForces({}, {}, s);
    EXPECT_EQ(f.main_force_N, 0.0);
    EXPECT_EQ(f.feed_force_N, 0.0);
    EXPECT_EQ(f.power_W, 0.0);
  }
}

TEST(SawGeometry, ValidateNamesKeyAndValue) {
  EXPECT_NO_THROW(SawGeometry{}.validate());
  SawGeometry g;
  g.kerf_m = 1.0e-3;  // narrower than the plate: the blade could not enter its own kerf
  try {
    g.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "saw.kerf_m = 0.001: expected plate_m < kerf_m < blade_radius_m");
  }
  g = {};
  g.teeth = 0;
  EXPECT_THROW(g.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace skyprune::cutting
