// Golden-section search for the minimum of a convex (unimodal) function on an interval.
#pragma once

#include <cmath>

namespace skyprune {

/// The search's last bracket: the minimum lies in [a, b]; c < d are its two inner points and fc,
/// fd the function there.
struct GoldenBracket {
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0, fc = 0.0, fd = 0.0;
};

/// Narrows [lo, hi] around the minimum of f for at most max_iterations steps, stopping early once
/// the bracket is no wider than tolerance. Each step costs one evaluation of f.
template <class F> GoldenBracket goldenSection(F f, double lo, double hi, int max_iterations, double tolerance) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  GoldenBracket s;
  s.a = lo;
  s.b = hi;
  s.c = s.b - g * (s.b - s.a);
  s.d = s.a + g * (s.b - s.a);
  s.fc = f(s.c);
  s.fd = f(s.d);
  for (int i = 0; i < max_iterations && s.b - s.a > tolerance; ++i) {
    if (s.fc <= s.fd) {
      s.b = s.d;
      s.d = s.c;
      s.fd = s.fc;
      s.c = s.b - g * (s.b - s.a);
      s.fc = f(s.c);
    } else {
      s.a = s.c;
      s.c = s.d;
      s.fc = s.fd;
      s.d = s.a + g * (s.b - s.a);
      s.fd = f(s.d);
    }
  }
  return s;
}

}  // namespace skyprune
