#include "cutting/kerf_geometry.h"

#include <cassert>
#include <cmath>
#include <limits>

namespace skyprune::cutting {

double engagedWidth_m(double depth_m, double diameter_m) {
  if (!(depth_m > 0.0 && depth_m < diameter_m)) return 0.0;
  return 2.0 * std::sqrt(depth_m * (diameter_m - depth_m));
}

double commonChord_m(double blade_radius_m, double branch_radius_m, double center_distance_m) {
  assert(blade_radius_m > 0.0 && branch_radius_m > 0.0 && center_distance_m >= 0.0);
  const double R = blade_radius_m;
  const double r = branch_radius_m;
  const double c = center_distance_m;
  if (c >= R + r || c <= std::abs(R - r)) return 0.0;
  // Each factor is positive inside the crossing range; (R + r - c) is the saw's depth s, computed
  // once here rather than recovered from a difference of squares.
  const double product = (c + R + r) * (c + R - r) * (c - R + r) * (R + r - c);
  return std::sqrt(product) / c;
}

double removalRate_m3ps(double kerf_m, double width_m, double feed_mps) {
  return feed_mps > 0.0 ? kerf_m * width_m * feed_mps : 0.0;
}

double cutThroughTime_s(double diameter_m, double feed_mps) {
  if (!(feed_mps > 0.0)) return std::numeric_limits<double>::infinity();
  return diameter_m / feed_mps;
}

}  // namespace skyprune::cutting
