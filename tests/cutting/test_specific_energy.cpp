// Specific cutting energy (docs/model.md §8): units, the size-effect law and its floor and cap.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "cutting/specific_energy.h"

namespace skyprune::cutting {
namespace {

/// The size-effect law (the scenario's default is the paper's constant K).
SpecificEnergyConfig sizeEffect() {
  SpecificEnergyConfig c;
  c.model = SpecificEnergyConfig::Model::SizeEffect;
  return c;
}

constexpr double kJpm3PerJpmm3 = 1e9;  // 1 J/mm^3 = 1e9 J/m^3

TEST(ChipThickness, FeedPerTooth) {
  // 3 cm/s, 24 teeth, 148 rev/s: 0.03 / (24 * 148) = 8.45 um.
  const double omega = 2.0 * std::numbers::pi * 148.0;
  EXPECT_DOUBLE_EQ(chipThickness_m(0.03, 24, omega), 0.03 / (24.0 * 148.0));
  EXPECT_EQ(chipThickness_m(0.0, 24, omega), 0.0);
  EXPECT_EQ(chipThickness_m(-0.01, 24, omega), 0.0);
  EXPECT_TRUE(std::isinf(chipThickness_m(0.03, 24, 0.0)));
}

TEST(SpecificEnergy, SizeEffectGoldenValuesInSI) {
  // docs/model.md §8: hardwood at drone chips (12 um) ~0.25 J/mm^3, at sawmill chips (0.1 mm) ~0.09;
  // softwood at 12 um ~0.17. Exact: 0.85 * 33 / sqrt(0.012) = 256.06 N/mm^2 = 2.5606e8 J/m^3.
  // A slip in the mm <-> m conversion would be off by sqrt(1000) ~ 32x, one in N/mm^2 <-> J/m^3 by
  // 1000x; the 10 % band catches both.
  constexpr double kRoundedRelTol = 0.10;  // docs/model.md quotes two significant figures
  SpecificEnergyConfig hard = sizeEffect();
  EXPECT_NEAR(specificEnergy_Jpm3(hard, 12e-6), 0.85 * 33.0 / std::sqrt(0.012) * 1e6, 1e-3);
  EXPECT_NEAR(specificEnergy_Jpm3(hard, 12e-6), 0.25 * kJpm3PerJpmm3,
              kRoundedRelTol * 0.25 * kJpm3PerJpmm3);
  EXPECT_NEAR(specificEnergy_Jpm3(hard, 0.1e-3), 0.09 * kJpm3PerJpmm3,
              kRoundedRelTol * 0.09 * kJpm3PerJpmm3);
  SpecificEnergyConfig soft = sizeEffect();
  soft.k_E_Nmm15 = 22.0;
  EXPECT_NEAR(specificEnergy_Jpm3(soft, 12e-6), 0.17 * kJpm3PerJpmm3,
              kRoundedRelTol * 0.17 * kJpm3PerJpmm3);
}

TEST(SpecificEnergy, InverseSquareRootOnSeededSweep) {
  // K(4 h) = K(h) / 2 wherever neither h nor 4 h is floored or capped.
  constexpr double kRelTol = 1e-12;
  SpecificEnergyConfig c = sizeEffect();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> log_h(std::log(6e-6), std::log(0.5e-3));
  for (int k = 0; k < 200; ++k) {
    const double h = std::exp(log_h(rng));
    SCOPED_TRACE(h);
    const double k1 = specificEnergy_Jpm3(c, h), k4 = specificEnergy_Jpm3(c, 4.0 * h);
    EXPECT_NEAR(k4, 0.5 * k1, kRelTol * k1);
  }
}

TEST(SpecificEnergy, FloorCapAndConstant) {
  SpecificEnergyConfig c = sizeEffect();
  EXPECT_DOUBLE_EQ(specificEnergy_Jpm3(c, 1e-6), specificEnergy_Jpm3(c, c.chip_floor_m));
  EXPECT_DOUBLE_EQ(specificEnergy_Jpm3(c, 0.0), specificEnergy_Jpm3(c, c.chip_floor_m));
  c.chip_floor_m = 1e-7;  // below the floor the cap of 0.5 J/mm^3 takes over
  EXPECT_DOUBLE_EQ(specificEnergy_Jpm3(c, 1e-7), 0.5e9);
  EXPECT_EQ(specificEnergy_Jpm3(c, std::numeric_limits<double>::infinity()), 0.0);
  c.model = SpecificEnergyConfig::Model::Constant;
  EXPECT_DOUBLE_EQ(specificEnergy_Jpm3(c, 12e-6), 0.30e9);
  EXPECT_DOUBLE_EQ(specificEnergy_Jpm3(c, 1e-3), 0.30e9);
}

TEST(SpecificEnergyConfig, ValidateNamesKeyAndValue) {
  EXPECT_NO_THROW(SpecificEnergyConfig{}.validate());
  SpecificEnergyConfig c;
  c.k_E_Nmm15 = -1.0;
  try {
    c.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "specific_energy.k_E_Nmm15 = -1: expected > 0 (N/mm^1.5)");
  }
  c = {};
  c.chip_floor_m = 0.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace skyprune::cutting
