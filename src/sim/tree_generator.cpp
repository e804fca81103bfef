#include "sim/tree_generator.h"

#include <cmath>
#include <stdexcept>

namespace skyprune::sim {

namespace {

/// SplitMix64 (Steele, Lea and Flood 2014): a small generator whose stream is fixed by its seed on
/// every platform, unlike the standard library's distributions.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : x_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (x_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t x_;
};

}  // namespace

std::vector<GeneratedBranch> generateBranches(const TreeGeneratorConfig& g) {
  std::vector<GeneratedBranch> out(static_cast<std::size_t>(std::max(g.branches, 0)));
  if (out.empty()) return out;
  SplitMix64 rng(g.seed);
  const double n = static_cast<double>(out.size());
  double sum_w2 = 0.0;
  std::vector<double> w(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    GeneratedBranch& b = out[i];
    // Each draw in a fixed order, so that a branch's values do not depend on a later one's.
    const double band = rng.uniform();
    b.height_m = g.height_range_m[0] + (static_cast<double>(i) + band) / n * (g.height_range_m[1] - g.height_range_m[0]);
    b.azimuth_deg = rng.uniform(g.azimuths_deg[0], g.azimuths_deg[1]);
    const double elevation_deg = rng.uniform(g.elevations_deg[0], g.elevations_deg[1]);
    b.lean_deg = elevation_deg - 90.0;  // below 90: leaning outwards, away from the trunk
    w[i] = 1.0 + g.diameter_spread * rng.uniform(-1.0, 1.0);
    sum_w2 += w[i] * w[i];
  }
  // Leonardo's rule: sum of D_i^2 = D_trunk^2.
  const double scale = g.trunk_diameter_m / std::sqrt(sum_w2);
  for (std::size_t i = 0; i < out.size(); ++i) out[i].diameter_m = w[i] * scale;
  return out;
}

void validateGenerator(const TreeGeneratorConfig& g) {
  auto range = [](const char* key, const Eigen::Vector2d& r) {
    if (!(r[0] <= r[1])) {
      throw std::invalid_argument(std::string("tree.generator.") + key + " = [" + formatValue(r[0]) + ", " +
                                  formatValue(r[1]) + "]: expected [low, high] with low <= high");
    }
  };
  range("height_range_m", g.height_range_m);
  range("azimuths_deg", g.azimuths_deg);
  range("elevations_deg", g.elevations_deg);
  if (g.height_range_m[1] >= g.trunk_height_m) {
    throw std::invalid_argument("tree.generator.height_range_m = [" + formatValue(g.height_range_m[0]) + ", " +
                                formatValue(g.height_range_m[1]) + "]: expected below trunk_height_m (" +
                                formatValue(g.trunk_height_m) + " m)");
  }
}

}  // namespace skyprune::sim
