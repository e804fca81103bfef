#include "render/hud.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace skyprune::render {

std::pair<double, double> robustRange(const std::vector<double>& values, double tail_fraction) {
  std::vector<double> v;
  v.reserve(values.size());
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  if (v.empty()) return {-1.0, 1.0};
  std::sort(v.begin(), v.end());
  const double tail = std::clamp(tail_fraction, 0.0, 0.499);
  // Quantile q of the sorted samples, by linear interpolation between order statistics.
  const auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(pos));
    const std::size_t j = std::min(i + 1, v.size() - 1);
    return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
  };
  double lo = quantile(tail), hi = quantile(1.0 - tail);
  if (hi - lo < 1e-9 * std::max(1.0, std::abs(hi))) {
    lo -= 0.5;
    hi += 0.5;
  }
  return {lo, hi};
}

std::vector<double> niceTicks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo || count < 1) return ticks;
  const double raw = (hi - lo) / count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  // Multiples of the step, so zero is one whenever it is inside.
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) {
    const double t = k * step;
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

std::vector<HudEvent> activeBanners(const std::vector<HudEvent>& events, double t_s) {
  std::vector<HudEvent> up;
  for (const HudEvent& e : events) {
    if (e.t_s <= t_s && e.t_s > t_s - kBannerSeconds) up.push_back(e);
  }
  std::stable_sort(up.begin(), up.end(), [](const HudEvent& a, const HudEvent& b) { return a.t_s > b.t_s; });
  return up;
}

}  // namespace skyprune::render
