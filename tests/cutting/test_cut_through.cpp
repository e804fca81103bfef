// Closed loop of the blade alone (docs/model.md §8): the saw motor integrated at 1 ms against the cutting
// load of a steady feed (depth = u t), hardwood K(h), no snapping. Checks the envelope the default
// robot must show: at 3 cm/s a 4.5 cm branch cuts through, bigger ones stall.
//
// What this model gives (30 A unless noted), against docs/model.md's toy table:
//   4.5 cm: through, blade down to ~4800 rpm (table: 5500 rpm)
//   5.5 cm: stall at ~62 % of D (table: 57 %)
//   7 cm:   stall at ~41 % (table: 28-35 % for 7-8 cm; 8 cm here stalls at ~33 %)
//   60 A:   7 cm cuts through.
// The table is reproduced (5510 rpm, 58 %, 36 %, 8 cm 28 %) with the large-blade chord
// 2 sqrt(s (D - s)) and no bearing friction. The exact common chord is shorter at entry (by
// sqrt(R / (R + r)), 17 % for 7 cm), which delays the stall; the bearing friction (0.02 N m +
// viscous, ~4 % of the 30 A torque) makes the 4.5 cm dip deeper.
#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

#include "cutting/cutting_force.h"
#include "cutting/saw_motor.h"

namespace skyprune::cutting {
namespace {

constexpr double kDt_s = 1e-3;
constexpr double kRpmPerRadps = 60.0 / (2.0 * std::numbers::pi);

struct CutResult {
  bool through;
  double min_speed_radps;
  double stall_depth_fraction;  // depth / D when the stall flag rose (1 if through)
  double cut_energy_J;          // work the cut took from the blade
};

CutResult cutAtSteadyFeed(double D, double feed_mps, double current_limit_A = 30.0) {
  const SawGeometry geometry;
  SpecificEnergyConfig energy;  // hardwood: k_E 33, C_green 0.85, the size-effect law
  energy.model = SpecificEnergyConfig::Model::SizeEffect;
  SawMotorConfig mc;
  mc.current_limit_A = current_limit_A;
  SawMotor motor(mc);
  // Start at the unloaded equilibrium (spin-up is not part of the cut).
  const double k = mc.torqueConstant_NmpA();
  motor.reset((k * mc.supply_V / mc.resistance_ohm - mc.coulomb_Nm) /
              (k * k / mc.resistance_ohm + mc.viscous_Nmspr));
  CutResult r{false, motor.speed_radps(), 0.0, 0.0};
  for (int step = 0;; ++step) {
    const double depth = feed_mps * step * kDt_s;
    if (depth >= D) {
      r.through = true;
      r.stall_depth_fraction = 1.0;
      return r;
    }
    const CuttingForces f =
        cuttingForces(geometry, energy, {depth, D, feed_mps, motor.speed_radps()});
    r.cut_energy_J += f.power_W * kDt_s;
    const SawMotor::Output out = motor.update({true, f.motor_load_Nm, 0.0}, kDt_s);
    r.min_speed_radps = std::min(r.min_speed_radps, out.speed_radps);
    if (out.stalled) {
      r.stall_depth_fraction = depth / D;
      return r;
    }
  }
}

TEST(CutThrough, PaperBranchAtPaperFeedCutsThroughOnTheFlywheel) {
  // At mid-depth the cut wants ~0.8 kW, more than the 0.63 kW the 30 A limit gives: the blade must
  // give up speed (flywheel energy) but recover before stalling. Through, with the minimum speed
  // between the stall threshold (2220 rpm) and 75 % of no-load.
  const SawMotorConfig mc;
  const CutResult r = cutAtSteadyFeed(0.045, 0.03);
  RecordProperty("min_rpm_4p5cm_3cmps", static_cast<int>(r.min_speed_radps * kRpmPerRadps));
  EXPECT_TRUE(r.through);
  EXPECT_GT(r.min_speed_radps, mc.stall_fraction * mc.noLoadSpeed_radps());
  EXPECT_LT(r.min_speed_radps, 0.75 * mc.noLoadSpeed_radps());
  // Measured here: ~4800 rpm (docs/model.md's toy: 5500, see the header comment).
  EXPECT_NEAR(r.min_speed_radps * kRpmPerRadps, 4800.0, 300.0);
  // The cut's energy is ~ K b pi D^2 / 4 = 0.27 J/mm^3 * 2 mm * 1590 mm^2 ~ 0.9 kJ: about three
  // flywheels (280 J), "of the order of one cut".
  EXPECT_GT(r.cut_energy_J, 600.0);
  EXPECT_LT(r.cut_energy_J, 1200.0);
}

TEST(CutThrough, BiggerBranchesStallAtPaperFeed) {
  const CutResult r55 = cutAtSteadyFeed(0.055, 0.03);
  const CutResult r70 = cutAtSteadyFeed(0.07, 0.03);
  RecordProperty("stall_pct_5p5cm", static_cast<int>(100.0 * r55.stall_depth_fraction));
  RecordProperty("stall_pct_7cm", static_cast<int>(100.0 * r70.stall_depth_fraction));
  EXPECT_FALSE(r55.through);
  EXPECT_FALSE(r70.through);
  // The 7 cm branch stalls before its widest chord (its chord there is ~1.5x the 4.5 cm one);
  // the 5.5 cm one just past it, once the flywheel is spent.
  EXPECT_LT(r70.stall_depth_fraction, 0.5);
  EXPECT_GT(r55.stall_depth_fraction, 0.5);
  EXPECT_LT(r70.stall_depth_fraction, r55.stall_depth_fraction);
  EXPECT_NEAR(r55.stall_depth_fraction, 0.62, 0.03);
  EXPECT_NEAR(r70.stall_depth_fraction, 0.41, 0.03);
}

TEST(CutThrough, SmallBranchesAndBiggerMotor) {
  for (double D : {0.02, 0.03}) {
    SCOPED_TRACE(D);
    EXPECT_TRUE(cutAtSteadyFeed(D, 0.03).through);
  }
  // docs/model.md: at 60 A everything up to 7 cm cuts at 3 cm/s.
  EXPECT_TRUE(cutAtSteadyFeed(0.07, 0.03, 60.0).through);
  // A fast feed is carried by the flywheel: 4.5 cm at 25 cm/s takes 0.18 s and ~0.3 kJ.
  EXPECT_TRUE(cutAtSteadyFeed(0.045, 0.25).through);
  // ...but doubling the paper's feed stalls the 4.5 cm cut near its end.
  const CutResult fast = cutAtSteadyFeed(0.045, 0.06);
  EXPECT_FALSE(fast.through);
  EXPECT_GT(fast.stall_depth_fraction, 0.8);
}

}  // namespace
}  // namespace skyprune::cutting
