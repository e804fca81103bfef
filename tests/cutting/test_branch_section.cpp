// Branch ligament and the break-before-through criterion (docs/model.md §9): section properties against
// golden values and against an independent quadrature, allometry, and where allometric branches snap.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "cutting/branch_section.h"

namespace skyprune::cutting {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;
constexpr double kKn = 0.8;

// Independent implementation: the segment y >= d - R of a disc of radius R, integrated in
// theta (y = R cos theta, strip width 2 R sin theta, smooth integrands) with composite Simpson.
struct NumericSection {
  double area, centroid, inertia, fibre;
};
NumericSection numericSection(double D, double d) {
  const double R = 0.5 * D;
  const double alpha = std::acos((d - R) / R);
  constexpr int kN = 2000;  // even; Simpson error ~ (alpha / N)^4 ~ 1e-13
  const double h = alpha / kN;
  double a = 0.0, m1 = 0.0, m2 = 0.0;
  for (int i = 0; i <= kN; ++i) {
    const double t = i * h;
    const double wgt = (i == 0 || i == kN) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const double s = std::sin(t), c = std::cos(t);
    a += wgt * 2.0 * R * R * s * s;                 // dA = w |dy|
    m1 += wgt * 2.0 * R * R * R * c * s * s;         // y dA
    m2 += wgt * 2.0 * R * R * R * R * c * c * s * s; // y^2 dA
  }
  a *= h / 3.0;
  m1 *= h / 3.0;
  m2 *= h / 3.0;
  const double y = m1 / a;
  return {a, y, m2 - a * y * y, std::max(R - y, y - (d - R))};
}

TEST(LigamentSection, UncutIsTheFullDisc) {
  constexpr double kRelTol = 1e-12;
  for (double D : {0.01, 0.045, 0.2}) {
    SCOPED_TRACE(D);
    const LigamentSection s = ligamentSection(D, 0.0);
    EXPECT_NEAR(s.section_modulus_m3, kPi * D * D * D / 32.0, kRelTol * kPi * D * D * D / 32.0);
    EXPECT_NEAR(s.area_m2, kPi * D * D / 4.0, kRelTol * kPi * D * D / 4.0);
    EXPECT_NEAR(s.inertia_m4, kPi * std::pow(D, 4) / 64.0, kRelTol * kPi * std::pow(D, 4) / 64.0);
    EXPECT_NEAR(s.centroid_offset_m, 0.0, 1e-15 * D);
    EXPECT_NEAR(s.extreme_fibre_m, 0.5 * D, 1e-15 * D);
  }
}

TEST(LigamentSection, HalfCutIsTheHalfDisc) {
  // Half disc: A = pi R^2 / 2, y = 4 R / (3 pi), I_c = (pi / 8 - 8 / (9 pi)) R^4, c_max = R - y.
  constexpr double kRelTol = 1e-12;
  constexpr double kD = 0.045, kR = 0.5 * kD;
  const LigamentSection s = ligamentSection(kD, kR);
  const double y = 4.0 * kR / (3.0 * kPi);
  const double ic = (kPi / 8.0 - 8.0 / (9.0 * kPi)) * std::pow(kR, 4);
  EXPECT_NEAR(s.area_m2, 0.5 * kPi * kR * kR, kRelTol * kR * kR);
  EXPECT_NEAR(s.centroid_offset_m, y, kRelTol * kR);
  EXPECT_NEAR(s.inertia_m4, ic, kRelTol * ic);
  EXPECT_NEAR(s.extreme_fibre_m, kR - y, kRelTol * kR);
  EXPECT_NEAR(s.section_modulus_m3, ic / (kR - y), kRelTol * ic / kR);
}

TEST(LigamentSection, MatchesQuadratureOnSeededSweep) {
  // Quadrature I_c suffers the same cancellation as the closed form for thin segments, so compare
  // up to d = 0.95 D (remaining half-angle > 0.45 rad), where both hold ~1e-10.
  constexpr double kRelTol = 1e-9;
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> dia(0.01, 0.1), frac(0.0, 0.95);
  for (int k = 0; k < 100; ++k) {
    const double D = dia(rng), d = frac(rng) * D;
    SCOPED_TRACE(testing::Message() << "D=" << D << " d=" << d);
    const LigamentSection s = ligamentSection(D, d);
    const NumericSection n = numericSection(D, d);
    EXPECT_NEAR(s.area_m2, n.area, kRelTol * n.area);
    EXPECT_NEAR(s.centroid_offset_m, n.centroid, kRelTol * D);
    EXPECT_NEAR(s.inertia_m4, n.inertia, kRelTol * n.inertia);
    EXPECT_NEAR(s.extreme_fibre_m, n.fibre, kRelTol * D);
  }
}

TEST(LigamentSection, SeriesJoinsClosedFormAtTheSwitch) {
  // The thin-segment series takes over below a half-angle of 0.3 rad, i.e. d/D = (1 + cos 0.3) / 2.
  constexpr double kRelTol = 1e-10;
  constexpr double kD = 0.045;
  const double d_switch = 0.5 * kD * (1.0 + std::cos(0.3));
  const LigamentSection below = ligamentSection(kD, d_switch * (1.0 - 1e-13));
  const LigamentSection above = ligamentSection(kD, d_switch * (1.0 + 1e-13));
  EXPECT_NEAR(below.inertia_m4, above.inertia_m4, kRelTol * above.inertia_m4);
  EXPECT_NEAR(below.area_m2, above.area_m2, kRelTol * above.area_m2);
  EXPECT_NEAR(below.extreme_fibre_m, above.extreme_fibre_m, kRelTol * above.extreme_fibre_m);
  EXPECT_NEAR(below.section_modulus_m3, above.section_modulus_m3, kRelTol * above.section_modulus_m3);
}

TEST(LigamentSection, ShrinksMonotonicallyToNothing) {
  constexpr double kD = 0.045;
  constexpr int kSteps = 20000;
  LigamentSection prev = ligamentSection(kD, 0.0);
  for (int k = 1; k <= kSteps; ++k) {
    const double d = kD * k / kSteps;
    SCOPED_TRACE(d);
    const LigamentSection s = ligamentSection(kD, d);
    ASSERT_GE(s.inertia_m4, 0.0);
    ASSERT_LT(s.area_m2, prev.area_m2);
    ASSERT_LE(s.inertia_m4, prev.inertia_m4);
    ASSERT_LE(s.section_modulus_m3, prev.section_modulus_m3);
    prev = s;
  }
  EXPECT_EQ(prev.area_m2, 0.0);
  EXPECT_EQ(prev.section_modulus_m3, 0.0);
  // A -> 0 like a parabolic segment, (4/3) c h with c ~ sqrt(2 R h): at h = 1e-6 D, A / A0 ~ 2e-9.
  const LigamentSection thin = ligamentSection(kD, kD * (1.0 - 1e-6));
  EXPECT_GT(thin.area_m2, 0.0);
  EXPECT_LT(thin.area_m2, 1e-8 * kPi * kD * kD / 4.0);
}

TEST(BendingStress, MomentOverSectionModulus) {
  const LigamentSection s = ligamentSection(0.045, 0.02);
  EXPECT_DOUBLE_EQ(bendingStress_Pa(30.0, s), 30.0 / s.section_modulus_m3);
  EXPECT_EQ(bendingStress_Pa(0.0, s), 0.0);
  EXPECT_TRUE(std::isinf(bendingStress_Pa(1.0, ligamentSection(0.045, 0.045))));
}

TEST(Allometry, FitInCentimetres) {
  EXPECT_NEAR(allometricLength_m(0.045), 1.02 * std::pow(4.5, 0.78), 1e-12);  // 3.30 m
  EXPECT_NEAR(allometricMass_kg(0.045), 0.043 * std::pow(4.5, 2.79), 1e-12);  // 2.86 kg
  EXPECT_NEAR(allometricComDistance_m(0.045), 0.35 * allometricLength_m(0.045), 1e-15);
  EXPECT_NEAR(rootMoment_Nm(2.0, 1.0, 0.0, kG), 19.62, 1e-12);
  EXPECT_NEAR(rootMoment_Nm(2.0, 1.0, kPi / 3.0, kG), 9.81, 1e-12);  // raised 60 deg: half
  BranchAllometry bad;
  bad.com_fraction = 1.2;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

double snapFraction(double D, double mor_Pa) {
  const double M = rootMoment_Nm(allometricMass_kg(D), allometricComDistance_m(D), 0.0, kG);
  return snapDepth_m(D, M, mor_Pa, kKn) / D;
}

TEST(SnapDepth, IsWhereTheLigamentStressReachesTheLimit) {
  // The returned depth is the crossing of M c / I_c = k_n MOR, to the bisection's 1e-9 D.
  for (double D : {0.02, 0.03, 0.045}) {
    for (double mor : {55e6, 33e6}) {
      SCOPED_TRACE(testing::Message() << "D=" << D << " MOR=" << mor);
      const double M = rootMoment_Nm(allometricMass_kg(D), allometricComDistance_m(D), 0.0, kG);
      const double d = snapDepth_m(D, M, mor, kKn);
      EXPECT_GE(bendingStress_Pa(M, ligamentSection(D, d)), kKn * mor);
      EXPECT_LT(bendingStress_Pa(M, ligamentSection(D, d - 2e-9 * D)), kKn * mor);
    }
  }
  EXPECT_EQ(snapDepth_m(0.045, 0.0, 55e6), 0.045);   // no moment: never snaps
  EXPECT_EQ(snapDepth_m(0.045, 1e6, 55e6), 0.0);     // already past failure uncut
}

TEST(SnapDepth, AllometricBranchesHeldHorizontally) {
  // Uncut, the root stress M / S0 grows as D^(2.79 + 0.78 - 3) = D^0.57 (2.3 MPa at 2 cm, 3.6 MPa
  // at 4.5 cm), far below k_n MOR (26-44 MPa): S must shrink 7-19x before the ligament fails, which
  // takes a cut past 60 % of D. Hence: bigger branches and weaker wood snap at shallower depths, and all of
  // them within docs/model.md's "56-77 %". The fractions themselves, against the quadrature section:
  //   eucalyptus (55 MPa): 2 cm 0.737, 3 cm 0.711, 4.5 cm 0.682
  //   willow     (33 MPa): 2 cm 0.676, 3 cm 0.643, 4.5 cm 0.607
  constexpr double kFractionTol = 1e-3;  // rounding of the table
  struct Case {
    double D, mor, fraction;
  };
  for (const Case& c : {Case{0.02, 55e6, 0.737}, Case{0.03, 55e6, 0.711}, Case{0.045, 55e6, 0.682},
                        Case{0.02, 33e6, 0.676}, Case{0.03, 33e6, 0.643}, Case{0.045, 33e6, 0.607}}) {
    SCOPED_TRACE(testing::Message() << "D=" << c.D << " MOR=" << c.mor);
    const double f = snapFraction(c.D, c.mor);
    EXPECT_NEAR(f, c.fraction, kFractionTol);
    EXPECT_GT(f, 0.56);
    EXPECT_LT(f, 0.77);
    // Independent check: the quadrature section gives the limit stress at the same depth.
    const double M = rootMoment_Nm(allometricMass_kg(c.D), allometricComDistance_m(c.D), 0.0, kG);
    const NumericSection n = numericSection(c.D, f * c.D);
    EXPECT_NEAR(M * n.fibre / n.inertia, kKn * c.mor, 1e-6 * c.mor);
  }
  for (double mor : {55e6, 33e6}) {
    EXPECT_GT(snapFraction(0.02, mor), snapFraction(0.03, mor));
    EXPECT_GT(snapFraction(0.03, mor), snapFraction(0.045, mor));
  }
  for (double D : {0.02, 0.03, 0.045}) EXPECT_GT(snapFraction(D, 55e6), snapFraction(D, 33e6));
}

}  // namespace
}  // namespace skyprune::cutting
