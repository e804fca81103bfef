// Scalar helpers shared by the flight-control laws.
//
// Pure functions, no state. Angles in rad. See docs/model.md §4 (fal) and §5 (sig, sat).
#pragma once

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace skyprune::control {

// |x|^a for x >= 0, with exact shortcuts for the exponents the default gains use (1, 2, 1/2,
// 1/4): the control tick calls it a dozen times and std::pow costs ~100 instructions.
inline double powNonNegative(double x, double a) {
  assert(x >= 0.0);
  if (a == 1.0) return x;
  if (a == 2.0) return x * x;
  if (a == 0.5) return std::sqrt(x);
  if (a == 0.25) return std::sqrt(std::sqrt(x));
  // g2 = 5/3 (docs/model.md section 5) puts 5/3 and 2 - 5/3 = 1/3 in every tick: cube roots, to within
  // the rounding of the exponent itself.
  if (std::abs(a - 1.0 / 3.0) < 1e-12) return std::cbrt(x);
  if (std::abs(a - 5.0 / 3.0) < 1e-12) {
    const double c = std::cbrt(x);
    return x * c * c;
  }
  return std::pow(x, a);
}

// sig^a(x) = |x|^a sign(x) (docs/model.md §5). Defined for a >= 0; sig(0, a) = 0.
inline double sig(double x, double a) {
  if (x == 0.0) return 0.0;
  return std::copysign(powNonNegative(std::abs(x), a), x);
}

// Unit saturation: clamp to [-1, 1]. The boundary-layer replacement of sign() (docs/model.md §5).
inline double sat(double x) { return std::clamp(x, -1.0, 1.0); }

// Han's fal function (docs/model.md §4): |e|^alpha sign(e) outside the band |e| <= delta and the
// straight line e / delta^(1 - alpha) inside it. The two pieces meet at |e| = delta, so fal is
// continuous and odd; inside the band its slope is delta^(alpha - 1), which is what lets the
// bandwidth-tuned nonlinear ESO coincide with the linear one for small errors.
// Preconditions: 0 < alpha <= 1, delta > 0.
inline double fal(double e, double alpha, double delta) {
  assert(delta > 0.0);
  if (std::abs(e) > delta) return sig(e, alpha);
  return e / powNonNegative(delta, 1.0 - alpha);
}

// fal with the inner slope delta^(alpha - 1) precomputed (the observer calls it every tick).
inline double fal(double e, double alpha, double delta, double inner_slope) {
  if (std::abs(e) > delta) return sig(e, alpha);
  return e * inner_slope;
}

// Wrap an angle to (-pi, pi].
inline double wrapAngle(double a_rad) {
  constexpr double kPi = std::numbers::pi;
  if (a_rad > -kPi && a_rad <= kPi) return a_rad;  // already wrapped: the common case
  double r = std::remainder(a_rad, 2.0 * kPi);  // in [-pi, pi]
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

}  // namespace skyprune::control
