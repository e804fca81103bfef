#include "sim/job_route.h"

#include "common/golden_section.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace skyprune::sim {

double pointSegmentDistance_m(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0.0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

double segmentDistance_m(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& b0,
                         const Eigen::Vector3d& b1) {
  // Ericson, Real-Time Collision Detection, 5.1.9: the closest points of two segments, clamped.
  const Eigen::Vector3d d1 = a1 - a0, d2 = b1 - b0, r = a0 - b0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-18;
  double s = 0.0, t = 0.0;
  if (a <= kTiny && e <= kTiny) return r.norm();
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kTiny ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((a0 + s * d1) - (b0 + t * d2)).norm();
}

double polylineDistance_m(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const std::vector<Eigen::Vector3d>& line) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < line.size(); ++i) d = std::min(d, segmentDistance_m(a, b, line[i - 1], line[i]));
  return d;
}

bool legClear(const RouteWorld& world, const Eigen::Vector3d& a, const Eigen::Vector3d& b, int skip_a, int skip_b) {
  for (const Obstacle& o : world.obstacles) {
    if (o.owner >= 0 && (o.owner == skip_a || o.owner == skip_b)) continue;
    if (segmentDistance_m(a, b, o.a_W_m, o.b_W_m) < o.radius_m + o.keep_m) return false;
  }
  return true;
}

namespace {

Eigen::Vector3d ringPoint(const RouteWorld& w, double angle_rad, double z_m) {
  return {w.centre_xy_m.x() + w.ring_radius_m * std::cos(angle_rad), w.centre_xy_m.y() + w.ring_radius_m * std::sin(angle_rad),
          z_m};
}

double angleOf(const RouteWorld& w, const Eigen::Vector3d& p) {
  return std::atan2(p.y() - w.centre_xy_m.y(), p.x() - w.centre_xy_m.x());
}

/// One candidate: out to the ring, to the altitude, round the ring (direction +1 CCW, -1 CW), down
/// or up to the end's height, in to the end.
Route candidate(const RouteWorld& w, const Eigen::Vector3d& from, const Eigen::Vector3d& to, double z_transit_m,
                int direction) {
  Route r;
  const double th0 = angleOf(w, from), th1 = angleOf(w, to);
  double sweep = th1 - th0;
  if (direction > 0) {
    while (sweep < 0.0) sweep += 2.0 * M_PI;
  } else {
    while (sweep > 0.0) sweep -= 2.0 * M_PI;
  }
  if (std::abs(sweep) >= 2.0 * M_PI - 1e-9) sweep = 0.0;  // the same angle: no arc
  auto add = [&r](const Eigen::Vector3d& p) {
    if (r.points_W_m.empty() || (p - r.points_W_m.back()).norm() > 1e-6) r.points_W_m.push_back(p);
  };
  add(from);
  add(ringPoint(w, th0, from.z()));
  add(ringPoint(w, th0, z_transit_m));
  const int chords = std::max(1, static_cast<int>(std::ceil(std::abs(sweep) / w.arc_step_rad)));
  for (int k = 1; k <= chords; ++k) add(ringPoint(w, th0 + sweep * k / chords, z_transit_m));
  add(ringPoint(w, th1, to.z()));
  add(to);
  for (std::size_t i = 1; i < r.points_W_m.size(); ++i) r.length_m += (r.points_W_m[i] - r.points_W_m[i - 1]).norm();
  return r;
}

}  // namespace

Route planRoute(const RouteWorld& w, const Eigen::Vector3d& from, const Eigen::Vector3d& to, int from_owner, int to_owner) {
  std::vector<double> altitudes = {from.z(), to.z(), std::max(from.z(), to.z()) + w.altitude_step_m,
                                   std::min(from.z(), to.z()) - w.altitude_step_m,
                                   std::max(from.z(), to.z()) + 2.0 * w.altitude_step_m};
  Route best;
  for (double z : altitudes) {
    if (z < w.min_altitude_m) continue;
    for (int direction : {+1, -1}) {
      Route r = candidate(w, from, to, z, direction);
      const std::size_t n = r.points_W_m.size();
      bool clear = true;
      for (std::size_t i = 1; i < n && clear; ++i) {
        // The first leg leaves the start's own branch, the last one comes to the end's.
        const int skip_a = i == 1 ? from_owner : -1;
        const int skip_b = i == n - 1 ? to_owner : -1;
        clear = legClear(w, r.points_W_m[i - 1], r.points_W_m[i], skip_a, skip_b);
      }
      if (!clear) continue;
      r.clear = true;
      if (!best.clear || r.length_m < best.length_m - 1e-9) best = r;
    }
  }
  return best;
}

RobotHull::Part hullPart(const std::vector<Eigen::Vector3d>& v) {
  RobotHull::Part part;
  if (v.empty()) return part;
  Eigen::Vector3d lo = v.front(), hi = v.front();
  for (const Eigen::Vector3d& p : v) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  part.lo_B_m = lo;
  part.hi_B_m = hi;
  part.centre_B_m = (lo + hi) / 2.0;
  const Eigen::Vector3d size = hi - lo;
  const double width = std::max(size.x(), size.y());
  part.disc = width > 0.0 && std::abs(size.x() - size.y()) < 0.05 * width && size.z() < 0.1 * width;
  if (part.disc) {
    for (const Eigen::Vector3d& p : v) part.radius_m = std::max(part.radius_m, (p - part.centre_B_m).head<2>().norm());
    part.half_height_m = size.z() / 2.0;
    part.bound_m = std::hypot(part.radius_m, part.half_height_m);
  } else {
    part.bound_m = size.norm() / 2.0;
  }
  return part;
}

double hullPartDistance_m(const RobotHull::Part& part, const Eigen::Vector3d& p) {
  if (part.disc) {
    const Eigen::Vector3d q = p - part.centre_B_m;
    const double radial = std::max(q.head<2>().norm() - part.radius_m, 0.0);
    const double axial = std::max(std::abs(q.z()) - part.half_height_m, 0.0);
    return std::hypot(radial, axial);
  }
  return (p - p.cwiseMax(part.lo_B_m).cwiseMin(part.hi_B_m)).norm();
}

namespace {

/// The closest approach of the segment [a, b] to a part: the distance to a convex set along a
/// segment is convex in the segment's parameter, so a golden-section search finds it (to 1e-4 of
/// the segment).
double segmentPartDistance_m(const RobotHull::Part& part, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  auto f = [&](double t) { return hullPartDistance_m(part, a + t * (b - a)); };
  const GoldenBracket s = goldenSection(f, 0.0, 1.0, 24, 0.0);
  return std::min({s.fc, s.fd, f(0.0), f(1.0)});
}

bool hullPoseClear(const RouteWorld& w, const RobotHull& hull, const Eigen::Vector3d& p_W, const Eigen::Matrix3d& R_BW,
                   int skip_owner, double margin_m) {
  for (const Obstacle& o : w.obstacles) {
    if (o.owner >= 0 && o.owner == skip_owner) continue;
    const double keep = o.radius_m + o.hull_keep_m + margin_m;
    const Eigen::Vector3d a = R_BW * (o.a_W_m - p_W), b = R_BW * (o.b_W_m - p_W);
    if (pointSegmentDistance_m(Eigen::Vector3d::Zero(), a, b) > hull.radius_m + keep) continue;
    for (const RobotHull::Part& part : hull.parts) {
      if (pointSegmentDistance_m(part.centre_B_m, a, b) > part.bound_m + keep) continue;
      if (segmentPartDistance_m(part, a, b) < keep) return false;
    }
  }
  return true;
}

}  // namespace

bool hullPathClear(const RouteWorld& w, const RobotHull& hull, const std::vector<Eigen::Vector3d>& path, double yaw_rad,
                   int skip_owner, double margin_m, double step_m) {
  const Eigen::Matrix3d R_BW = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose();
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (i == 0) {
      if (!hullPoseClear(w, hull, path[0], R_BW, skip_owner, margin_m)) return false;
      continue;
    }
    const Eigen::Vector3d d = path[i] - path[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step_m)));
    for (int k = 1; k <= n; ++k) {
      if (!hullPoseClear(w, hull, path[i - 1] + d * (static_cast<double>(k) / n), R_BW, skip_owner, margin_m)) return false;
    }
  }
  return true;
}

RoutePoint pointAlong(const Route& route, double s_m, double speed_mps) {
  RoutePoint out;
  const std::vector<Eigen::Vector3d>& p = route.points_W_m;
  out.v_W_mps.setZero();
  if (p.empty()) {
    out.p_W_m.setZero();
    return out;
  }
  out.p_W_m = p.back();
  if (route.length_m <= 0.0 || s_m >= route.length_m) return out;
  out.fraction = std::max(0.0, s_m) / route.length_m;
  double left_m = std::max(0.0, s_m);
  for (std::size_t i = 1; i < p.size(); ++i) {
    const Eigen::Vector3d d = p[i] - p[i - 1];
    const double len = d.norm();
    if (left_m <= len && len > 0.0) {
      out.p_W_m = p[i - 1] + d * (left_m / len);
      out.v_W_mps = d / len * speed_mps;
      return out;
    }
    left_m -= len;
  }
  return out;
}

std::pair<double, double> trapezoid(double length_m, double speed_mps, double accel_mps2, double t_s) {
  if (length_m <= 0.0 || t_s <= 0.0) return {0.0, 0.0};
  // A triangle when the route is too short to reach the cruise speed.
  const double v = std::min(speed_mps, std::sqrt(accel_mps2 * length_m));
  const double t_ramp = v / accel_mps2, s_ramp = 0.5 * v * t_ramp;
  const double t_cruise = (length_m - 2.0 * s_ramp) / v;
  if (t_s < t_ramp) return {0.5 * accel_mps2 * t_s * t_s, accel_mps2 * t_s};
  if (t_s < t_ramp + t_cruise) return {s_ramp + v * (t_s - t_ramp), v};
  const double tb = t_s - t_ramp - t_cruise;
  if (tb >= t_ramp) return {length_m, 0.0};
  return {length_m - 0.5 * accel_mps2 * (t_ramp - tb) * (t_ramp - tb), v - accel_mps2 * tb};
}

}  // namespace skyprune::sim
