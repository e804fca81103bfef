// Kerf geometry (docs/model.md §8): chord and common chord against their closed forms, removal rate,
// time to cut through.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "cutting/kerf_geometry.h"

namespace skyprune::cutting {
namespace {

// Textbook form of the common chord, 2 sqrt(R^2 - x^2) with x the distance from the blade centre
// to the chord; loses digits when R >> r, so it is only used where R and r are comparable.
double chordTextbook(double R, double r, double c) {
  const double x = (c * c + R * R - r * r) / (2.0 * c);
  return 2.0 * std::sqrt(R * R - x * x);
}

TEST(EngagedWidth, ChordOfTheBranchDisc) {
  constexpr double kD = 0.045;
  EXPECT_DOUBLE_EQ(engagedWidth_m(0.5 * kD, kD), kD);  // widest at the centre
  EXPECT_DOUBLE_EQ(engagedWidth_m(0.01, kD), 2.0 * std::sqrt(0.01 * 0.035));
  EXPECT_DOUBLE_EQ(engagedWidth_m(0.01, kD), engagedWidth_m(kD - 0.01, kD));  // symmetric
  EXPECT_EQ(engagedWidth_m(0.0, kD), 0.0);
  EXPECT_EQ(engagedWidth_m(kD, kD), 0.0);
  EXPECT_EQ(engagedWidth_m(-0.001, kD), 0.0);
  EXPECT_EQ(engagedWidth_m(0.05, kD), 0.0);
}

TEST(CommonChord, MatchesTextbookFormOnSeededSweep) {
  // Both forms are exact; the textbook one carries ~1e-13 relative round-off at these sizes.
  constexpr double kRelTol = 1e-9;
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> blade(0.05, 0.2), branch(0.005, 0.05), where(0.0, 1.0);
  for (int k = 0; k < 500; ++k) {
    const double R = blade(rng), r = branch(rng);
    const double lo = std::abs(R - r), hi = R + r;
    const double c = lo + (hi - lo) * (0.001 + 0.998 * where(rng));
    std::ostringstream in;
    in << "R=" << R << " r=" << r << " c=" << c;
    SCOPED_TRACE(in.str());
    const double w = commonChord_m(R, r, c);
    EXPECT_NEAR(w, chordTextbook(R, r, c), kRelTol * w);
    EXPECT_NEAR(w, commonChord_m(r, R, c), 1e-14 * w);  // either circle may be the blade
    EXPECT_LE(w, 2.0 * std::min(R, r) * (1.0 + 1e-15));  // never longer than the smaller diameter
  }
}

TEST(CommonChord, TendsToBranchChordForLargeBlade) {
  // With c = R + r - s: w = sqrt(s (2r - s)(2R - s)(2R + 2r - s)) / (R + r - s)
  //                       = 2 sqrt(s (D - s)) (1 + O(r / R)).
  constexpr double kD = 0.045, kS = 0.012;
  const double w_inf = engagedWidth_m(kS, kD);
  double prev_err = std::numeric_limits<double>::infinity();
  for (double R : {0.075, 0.75, 7.5, 75.0, 750.0}) {
    SCOPED_TRACE(R);
    const double err = std::abs(commonChord_m(R, 0.5 * kD, R + 0.5 * kD - kS) / w_inf - 1.0);
    EXPECT_LT(err, prev_err);  // converges monotonically
    prev_err = err;
  }
  // Relative error of the large-blade formula is ~ r/(2R) at the entry; at R = 750 m ~ 1e-5, and
  // the floating-point recovery of s from c costs ~ eps R / s ~ 1e-11.
  EXPECT_LT(prev_err, 1e-4);
  // For the real 150 mm blade the blade's curvature matters: the exact chord is shorter.
  EXPECT_LT(commonChord_m(0.075, 0.5 * kD, 0.075 + 0.5 * kD - kS), w_inf);
}

TEST(CommonChord, ZeroWhenCirclesDoNotCross) {
  EXPECT_EQ(commonChord_m(0.075, 0.0225, 0.2), 0.0);               // disjoint: not yet in the wood
  EXPECT_EQ(commonChord_m(0.075, 0.0225, 0.075 + 0.0225), 0.0);    // touching from outside
  EXPECT_EQ(commonChord_m(0.075, 0.0225, 0.075 - 0.0225), 0.0);    // touching from inside: through
  EXPECT_EQ(commonChord_m(0.075, 0.0225, 0.01), 0.0);              // branch inside the blade disc
}

TEST(RemovalRate, KerfTimesWidthTimesFeed) {
  EXPECT_DOUBLE_EQ(removalRate_m3ps(2.0e-3, 0.045, 0.03), 2.7e-6);  // 2.7 cm^3/s
  EXPECT_EQ(removalRate_m3ps(2.0e-3, 0.045, -0.03), 0.0);           // backing out cuts nothing
  EXPECT_EQ(removalRate_m3ps(2.0e-3, 0.0, 0.03), 0.0);
}

TEST(CutThroughTime, DiameterOverFeed) {
  EXPECT_DOUBLE_EQ(cutThroughTime_s(0.045, 0.03), 1.5);  // docs/model.md §8 and §11: 1.5 s
  EXPECT_TRUE(std::isinf(cutThroughTime_s(0.045, 0.0)));
  EXPECT_TRUE(std::isinf(cutThroughTime_s(0.045, -0.01)));
}

}  // namespace
}  // namespace skyprune::cutting
