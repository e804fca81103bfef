#include "physics/line_distance.h"

#include <Eigen/Geometry>

#include <btBulletCollisionCommon.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace skyprune::physics {

namespace {
/// The conductor's radius as a capsule (m): GJK is robust on volumes, not on bare segments.
constexpr double kConductorRadius_m = 0.01;
/// A span is queried when its bound is below the best distance so far plus this (m): a thousand
/// times GJK's tolerance on these shapes, so no span that could be the nearest is passed over.
constexpr double kBoundSlack_m = 1e-3;

Eigen::Vector3d toEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

double pointSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0.0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

/// Span's pose: origin at its middle, +x along it.
btTransform spanPose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d x = (b - a).normalized();
  const Eigen::Vector3d m = 0.5 * (a + b);
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitX().cross(x);
  btTransform T;
  T.setIdentity();
  if (axis.norm() > 1e-12) {
    const Eigen::Vector3d u = axis.normalized();
    T.setRotation(btQuaternion(btVector3(u.x(), u.y(), u.z()), std::acos(std::clamp(x.x(), -1.0, 1.0))));
  } else if (x.x() < 0.0) {
    T.setRotation(btQuaternion(btVector3(0, 0, 1), M_PI));
  }
  T.setOrigin(btVector3(m.x(), m.y(), m.z()));
  return T;
}

/// GJK distance between two convex shapes (negative when they overlap).
double gjk(const btConvexShape& a, const btTransform& Ta, const btConvexShape& b, const btTransform& Tb) {
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector detector(&a, &b, &simplex, &epa);
  btGjkPairDetector::ClosestPointInput in;
  in.m_transformA = Ta;
  in.m_transformB = Tb;
  btPointCollector out;
  detector.getClosestPoints(in, out, nullptr);
  return out.m_hasResult ? out.m_distance : std::numeric_limits<double>::infinity();
}
}  // namespace

LineDistance::LineDistance(const std::vector<Eigen::Vector3d>& points_W_m) {
  for (std::size_t i = 1; i < points_W_m.size(); ++i) {
    Span s;
    s.a = points_W_m[i - 1];
    s.b = points_W_m[i];
    s.shape = std::make_unique<btCapsuleShapeX>(kConductorRadius_m, (s.b - s.a).norm());
    spans_.push_back(std::move(s));
  }
}

LineDistance::~LineDistance() = default;

double LineDistance::distance_m(const btCollisionObject& body, double beyond_m) const {
  if (spans_.empty()) return std::numeric_limits<double>::infinity();
  ++stats_.queries;
  const btBroadphaseProxy* proxy = body.getBroadphaseHandle();
  if (proxy == nullptr) return computed_m(body, beyond_m);  // in no world: nothing to know it by
  const btTransform& T = body.getWorldTransform();
  const btMatrix3x3& R = T.getBasis();
  const btVector3& o = T.getOrigin();
  Last& last = last_[&body];
  if (last.proxy_id == proxy->m_uniqueId && std::isfinite(beyond_m)) {
    // How far any point of the shape can have moved: |do| + |R1 - R0| reach, where the rotation's
    // chord |R1 - R0| (spectral norm) is 2 sin(theta/2) = sqrt(3 - trace(R0^T R1)).
    double trace = 0.0;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) trace += last.R_W[3 * r + c] * R[r][c];
    }
    const double chord = std::sqrt(std::max(0.0, 3.0 - trace));
    const double moved_m =
        std::sqrt((o.x() - last.origin_W_m[0]) * (o.x() - last.origin_W_m[0]) +
                  (o.y() - last.origin_W_m[1]) * (o.y() - last.origin_W_m[1]) +
                  (o.z() - last.origin_W_m[2]) * (o.z() - last.origin_W_m[2])) +
        chord * last.reach_m;
    if (moved_m == 0.0 && last.exact) {
      // Not moved at all (a piece asleep on the ground): the exact answer is the last one, bit for
      // bit (the same query on the same pose).
      ++stats_.motion_bound;
      return last.distance_m;
    }
    const double bound_m = last.distance_m - moved_m;
    if (bound_m > beyond_m + kBoundSlack_m) {
      ++stats_.motion_bound;
      return bound_m;
    }
  }
  const long exact_before = stats_.exact;
  const double d_m = computed_m(body, beyond_m);
  if (last.proxy_id != proxy->m_uniqueId) {
    btTransform identity;
    identity.setIdentity();
    btVector3 lo, hi;
    body.getCollisionShape()->getAabb(identity, lo, hi);
    const btVector3 far(std::max(-lo.x(), hi.x()), std::max(-lo.y(), hi.y()), std::max(-lo.z(), hi.z()));
    last.proxy_id = proxy->m_uniqueId;
    last.reach_m = far.length();
  }
  last.distance_m = d_m;
  last.exact = stats_.exact != exact_before;  // not the box's lower bound
  for (int r = 0; r < 3; ++r) {
    last.origin_W_m[r] = o[r];
    for (int c = 0; c < 3; ++c) last.R_W[3 * r + c] = R[r][c];
  }
  return d_m;
}

double LineDistance::computed_m(const btCollisionObject& body, double beyond_m) const {
  double best = std::numeric_limits<double>::infinity();
  const btCollisionShape* shape = body.getCollisionShape();
  const btTransform& T_body = body.getWorldTransform();
  // The bounding box's lower bound first: far from the line, no GJK.
  btVector3 lo, hi;
  shape->getAabb(T_body, lo, hi);
  const Eigen::Vector3d centre = toEigen(0.5 * (lo + hi));
  const double half_diagonal = 0.5 * (hi - lo).length();
  double lower = std::numeric_limits<double>::infinity();
  for (const Span& s : spans_) lower = std::min(lower, pointSegment(centre, s.a, s.b) - half_diagonal);
  if (lower > beyond_m) return lower;
  ++stats_.exact;

  // Per convex piece, the GJK only for the spans its own box could be nearer to than the best so
  // far: the span of the least bound first, then every span whose bound is below the best (by more
  // than kBoundSlack_m, far beyond GJK's error, so the minimum is the one over every span). A line
  // of many short spans then costs a point-segment distance per span and a few GJK queries, not a
  // GJK per span.
  auto convexDistance = [&](const btConvexShape& convex, const btTransform& T) {
    btVector3 clo, chi;
    convex.getAabb(T, clo, chi);
    const Eigen::Vector3d c = toEigen(0.5 * (clo + chi));
    const double r = 0.5 * (chi - clo).length();
    bounds_.resize(spans_.size());
    std::size_t first = 0;
    for (std::size_t i = 0; i < spans_.size(); ++i) {
      bounds_[i] = pointSegment(c, spans_[i].a, spans_[i].b) - r;
      if (bounds_[i] < bounds_[first]) first = i;
    }
    auto query = [&](std::size_t i) {
      const Span& s = spans_[i];
      best = std::min(best, gjk(convex, T, *s.shape, spanPose(s.a, s.b)) + kConductorRadius_m);
    };
    if (bounds_[first] < best + kBoundSlack_m) query(first);
    for (std::size_t i = 0; i < spans_.size(); ++i) {
      if (i != first && bounds_[i] < best + kBoundSlack_m) query(i);
    }
  };
  if (shape->isCompound()) {
    const auto* compound = static_cast<const btCompoundShape*>(shape);
    for (int i = 0; i < compound->getNumChildShapes(); ++i) {
      const btCollisionShape* child = compound->getChildShape(i);
      if (!child->isConvex()) continue;
      convexDistance(*static_cast<const btConvexShape*>(child), T_body * compound->getChildTransform(i));
    }
  } else if (shape->isConvex()) {
    convexDistance(*static_cast<const btConvexShape*>(shape), T_body);
  }
  return std::max(0.0, best);
}

}  // namespace skyprune::physics
