#include "sim/corridor_plan.h"

#include "common/golden_section.h"
#include "sim/job_route.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace skyprune::sim {

namespace {

/// The surface's gap to one span [a, b] at s.
double spanGap_m(const BranchAxis& br, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s_m) {
  return pointSegmentDistance_m(br.at_W_m(s_m), a, b) - br.diameterAt_m(s_m) / 2.0;
}

/// The minimum of a convex f on [lo, hi] by golden-section search (to ~1e-12 of the interval).
template <class F> double convexArgmin(F f, double lo, double hi) {
  const GoldenBracket s = goldenSection(f, lo, hi, 120, 1e-12);
  const double m = (s.a + s.b) / 2.0;
  // The ends, where a monotone f has its minimum.
  double best = m, fbest = f(m);
  for (double e : {lo, hi}) {
    if (f(e) < fbest) {
      best = e;
      fbest = f(e);
    }
  }
  return best;
}

/// The s in [lo, hi] where f crosses level, f(lo) and f(hi) on either side (bisection to 1e-10 m).
template <class F> double crossing(F f, double lo, double hi, double level) {
  const bool lo_inside = f(lo) < level;
  for (int i = 0; i < 200 && hi - lo > 1e-10; ++i) {
    const double m = (lo + hi) / 2.0;
    if ((f(m) < level) == lo_inside) lo = m; else hi = m;
  }
  return (lo + hi) / 2.0;
}

}  // namespace

Eigen::Vector3d BranchAxis::at_W_m(double s_m) const {
  const double L = length_m();
  return L > 0.0 ? Eigen::Vector3d(base_W_m + (tip_W_m - base_W_m) * (s_m / L)) : base_W_m;
}

double BranchAxis::diameterAt_m(double s_m) const {
  const double L = length_m();
  const double f = L > 0.0 ? std::clamp(s_m / L, 0.0, 1.0) : 0.0;
  return base_diameter_m + (tip_diameter_m - base_diameter_m) * f;
}

double surfaceGap_m(const BranchAxis& b, const std::vector<Eigen::Vector3d>& line, double s_m) {
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < line.size(); ++i) gap = std::min(gap, spanGap_m(b, line[i - 1], line[i], s_m));
  return gap;
}

Intrusion intrusion(const BranchAxis& b, const std::vector<Eigen::Vector3d>& line, double clearance_m) {
  Intrusion out;
  const double L = b.length_m();
  std::vector<std::pair<double, double>> runs;
  out.min_gap_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < line.size(); ++i) {
    auto f = [&](double s) { return spanGap_m(b, line[i - 1], line[i], s); };
    const double s_min = convexArgmin(f, 0.0, L);
    const double f_min = f(s_min);
    if (f_min < out.min_gap_m) {
      out.min_gap_m = f_min;
      out.deepest_m = s_min;
    }
    if (f_min >= clearance_m) continue;
    const double enter = f(0.0) < clearance_m ? 0.0 : crossing(f, 0.0, s_min, clearance_m);
    const double exit = f(L) < clearance_m ? L : crossing(f, s_min, L, clearance_m);
    runs.emplace_back(enter, exit);
  }
  if (runs.empty()) return out;
  std::sort(runs.begin(), runs.end());
  out.intrudes = true;
  out.enter_m = runs.front().first;
  double start = runs.front().first, end = runs.front().second;
  for (const auto& [a, e] : runs) {
    if (a > end) {
      out.inside_m = std::max(out.inside_m, end - start);
      start = a;
    }
    end = std::max(end, e);
  }
  out.inside_m = std::max(out.inside_m, end - start);
  out.exit_m = end;
  return out;
}

CutChoice chooseCut(const BranchAxis& b, const std::vector<Eigen::Vector3d>& line, const CutRules& rules) {
  CutChoice c;
  const Intrusion near = intrusion(b, line, rules.clearance_m + rules.margin_m);
  c.along_m = near.intrudes ? near.enter_m : b.length_m();
  c.diameter_m = b.diameterAt_m(c.along_m);
  if (c.along_m <= 1e-9) {
    c.reason = "corridor_at_parent";  // the branch's base is within the margin: cut it at its parent
  } else if (c.along_m < rules.stub_m) {
    c.reason = "within_stub";
  } else if (c.diameter_m > rules.saw.depth_m) {
    c.reason = "beyond_saw_depth";
  } else if (c.diameter_m > rules.saw.power_diameter_m) {
    c.reason = "beyond_saw_power";
  } else {
    c.ok = true;
  }
  return c;
}

FallPath fallPath(const BranchAxis& b, double cut_along_m, const std::vector<Eigen::Vector3d>& line, double ground_z_m) {
  FallPath f;
  const double h = std::max(b.length_m() - cut_along_m, 0.0);
  const double d1 = b.diameterAt_m(cut_along_m), d2 = b.tip_diameter_m;
  // The centroid of a frustum from its wide end: h (D1^2 + 2 D1 D2 + 3 D2^2) / (4 (D1^2 + D1 D2 + D2^2)).
  const double den = 4.0 * (d1 * d1 + d1 * d2 + d2 * d2);
  const double xbar = den > 0.0 ? h * (d1 * d1 + 2.0 * d1 * d2 + 3.0 * d2 * d2) / den : h / 2.0;
  f.com_W_m = b.at_W_m(cut_along_m + xbar);
  f.ground_W_m = Eigen::Vector3d(f.com_W_m.x(), f.com_W_m.y(), std::min(ground_z_m, f.com_W_m.z()));
  f.sweep_radius_m = std::max(xbar, h - xbar) + d1 / 2.0;
  f.line_gap_m = polylineDistance_m(f.com_W_m, f.ground_W_m, line) - f.sweep_radius_m;
  return f;
}

TwoCuts planTwoCuts(const BranchAxis& b, double inner_along_m, const std::vector<Eigen::Vector3d>& line,
                    double ground_z_m, double clearance_m, double step_m) {
  TwoCuts best;
  double best_gap = -std::numeric_limits<double>::infinity();
  const double L = b.length_m();
  const int n = static_cast<int>(std::floor((L - inner_along_m) / step_m));
  for (int k = 1; k < n; ++k) {
    const double outer = inner_along_m + k * step_m;
    const FallPath o = fallPath(b, outer, line, ground_z_m);
    // The piece between the cuts: the branch as if it ended at the outer cut.
    const BranchAxis shortened{b.base_W_m, b.at_W_m(outer), b.base_diameter_m, b.diameterAt_m(outer)};
    const FallPath i = fallPath(shortened, inner_along_m, line, ground_z_m);
    const double gap = std::min(o.line_gap_m, i.line_gap_m);
    if (gap > best_gap) {
      best_gap = gap;
      best.outer_along_m = outer;
      best.outer_fall = o;
      best.inner_fall = i;
    }
  }
  best.ok = best_gap >= clearance_m;
  return best;
}

std::vector<int> outsideInOrder(const std::vector<Eigen::Vector3d>& p, const Eigen::Vector2d& trunk_xy_m) {
  std::vector<int> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  auto radius = [&](int i) { return (p[static_cast<std::size_t>(i)].head<2>() - trunk_xy_m).norm(); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const double ra = radius(a), rb = radius(b);
    if (std::abs(ra - rb) > 1e-3) return ra > rb;
    return p[static_cast<std::size_t>(a)].z() > p[static_cast<std::size_t>(b)].z();
  });
  return order;
}

}  // namespace skyprune::sim
