#include "cutting/branch_section.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <numbers>

#include "common/config_check.h"

namespace skyprune::cutting {

namespace {

// Below this half-angle the thin-segment series replace the closed forms (see the header).
constexpr double kSeriesBelow_rad = 0.3;

// Dimensionless segment properties (R = 1): f = alpha - sin a cos a (A / R^2), one_minus_y =
// 1 - y / R (top fibre distance), ic = I_c / R^4.
struct UnitSegment {
  double f, one_minus_y, ic;
};

UnitSegment closedForm(double a) {
  const double s = std::sin(a), c = std::cos(a);
  const double f = a - s * c;
  const double y = 2.0 * s * s * s / (3.0 * f);
  const double io = 0.25 * (f + 2.0 * s * s * s * c);
  return {f, 1.0 - y, io - f * y * y};
}

// Taylor series about alpha = 0 of the same three quantities (derived symbolically; the first terms
// are those of a parabolic segment: A = (4/3) c h, centroid 2h/5 from the chord).
UnitSegment thinSeries(double a) {
  const double a2 = a * a;
  const double a3 = a2 * a;
  auto poly = [a2](std::initializer_list<double> coeffs) {  // sum c_k a^(2k), Horner
    double sum = 0.0;
    for (auto it = std::rbegin(coeffs); it != std::rend(coeffs); ++it) sum = sum * a2 + *it;
    return sum;
  };
  const double f = a3 * poly({2.0 / 3.0, -2.0 / 15.0, 4.0 / 315.0, -2.0 / 2835.0, 4.0 / 155925.0,
                              -4.0 / 6081075.0, 8.0 / 638512875.0});
  const double one_minus_y = a2 * poly({3.0 / 10.0, -41.0 / 1400.0, 13.0 / 14000.0,
                                        -1291.0 / 129360000.0, 121721.0 / 151351200000.0});
  const double ic = a3 * a3 * a * poly({2.0 / 175.0, -32.0 / 7875.0, 692.0 / 1010625.0,
                                        -43376.0 / 591215625.0, 351814.0 / 62077640625.0,
                                        -45328.0 / 135297421875.0});
  return {f, one_minus_y, ic};
}

}  // namespace

LigamentSection ligamentSection(double diameter_m, double depth_m) {
  assert(diameter_m > 0.0);
  const double R = 0.5 * diameter_m;
  const double d = std::clamp(depth_m, 0.0, diameter_m);
  if (d >= diameter_m) return {0.0, R, 0.0, 0.0, 0.0};
  const double alpha = std::acos(std::clamp((d - R) / R, -1.0, 1.0));
  const UnitSegment u = alpha < kSeriesBelow_rad ? thinSeries(alpha) : closedForm(alpha);

  LigamentSection s{};
  s.area_m2 = R * R * u.f;
  s.centroid_offset_m = R * (1.0 - u.one_minus_y);
  s.inertia_m4 = std::max(u.ic, 0.0) * R * R * R * R;
  // Fibres: the top of the disc at +R and the cut face at R cos(alpha) = d - R. The face distance
  // y - R cos a = R ((1 - cos a) - (1 - y / R)), with 1 - cos a = 2 sin^2(a / 2) kept exact.
  const double half = std::sin(0.5 * alpha);
  const double to_top = R * u.one_minus_y;
  const double to_face = R * (2.0 * half * half - u.one_minus_y);
  s.extreme_fibre_m = std::max(to_top, to_face);
  s.section_modulus_m3 = s.extreme_fibre_m > 0.0 ? s.inertia_m4 / s.extreme_fibre_m : 0.0;
  return s;
}

double bendingStress_Pa(double moment_Nm, const LigamentSection& section) {
  const double m = std::abs(moment_Nm);
  if (m == 0.0) return 0.0;
  if (!(section.section_modulus_m3 > 0.0)) return std::numeric_limits<double>::infinity();
  return m / section.section_modulus_m3;
}

void BranchAllometry::validate() const {
  using detail::require;
  auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
  require(positive(length_coeff_m), "allometry.length_coeff_m", length_coeff_m, "> 0 (m)");
  require(positive(length_exponent), "allometry.length_exponent", length_exponent, "> 0");
  require(positive(mass_coeff_kg), "allometry.mass_coeff_kg", mass_coeff_kg, "> 0 (kg)");
  require(positive(mass_exponent), "allometry.mass_exponent", mass_exponent, "> 0");
  require(com_fraction > 0.0 && com_fraction < 1.0, "allometry.com_fraction", com_fraction,
          "0 < com_fraction < 1");
}

namespace {
constexpr double kCmPerM = 100.0;
}

double allometricLength_m(double diameter_m, const BranchAllometry& fit) {
  assert(diameter_m >= 0.0);
  return fit.length_coeff_m * std::pow(diameter_m * kCmPerM, fit.length_exponent);
}

double allometricMass_kg(double diameter_m, const BranchAllometry& fit) {
  assert(diameter_m >= 0.0);
  return fit.mass_coeff_kg * std::pow(diameter_m * kCmPerM, fit.mass_exponent);
}

double allometricComDistance_m(double diameter_m, const BranchAllometry& fit) {
  return fit.com_fraction * allometricLength_m(diameter_m, fit);
}

double rootMoment_Nm(double mass_kg, double com_distance_m, double elevation_rad, double g_mps2) {
  return mass_kg * g_mps2 * com_distance_m * std::cos(elevation_rad);
}

double snapDepth_m(double diameter_m, double moment_Nm, double mor_Pa, double k_n) {
  assert(diameter_m > 0.0 && mor_Pa > 0.0 && k_n > 0.0);
  if (!(moment_Nm > 0.0)) return diameter_m;
  const double limit_Pa = k_n * mor_Pa;
  auto breaks = [&](double d) {
    return bendingStress_Pa(moment_Nm, ligamentSection(diameter_m, d)) >= limit_Pa;
  };
  if (breaks(0.0)) return 0.0;
  double lo = 0.0, hi = diameter_m;  // invariant: lo holds, hi breaks (S(D) = 0)
  const double tol = 1e-9 * diameter_m;
  while (hi - lo > tol) {
    const double mid = 0.5 * (lo + hi);
    (breaks(mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace skyprune::cutting
