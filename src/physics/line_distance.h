// Distance from a body's collision shape to a power line (a polyline of conductor), by Bullet's GJK
// closest points between each convex child of the body's shape and each span of the line (a thin
// capsule of the conductor's radius, which is added back: the distance is to the line's axis).
#pragma once

#include <Eigen/Core>

#include <memory>
#include <unordered_map>
#include <vector>

class btCollisionObject;
class btCapsuleShapeX;

namespace skyprune::physics {

class LineDistance {
 public:
  /// points_W_m: two or more points (fewer: no line, every distance +inf).
  explicit LineDistance(const std::vector<Eigen::Vector3d>& points_W_m);
  ~LineDistance();
  LineDistance(const LineDistance&) = delete;
  LineDistance& operator=(const LineDistance&) = delete;

  /// Closest distance (m) between the body's collision surface and the line's axis; 0 when they
  /// touch. Callers that only need the distance when it is below a bound pass that bound (+inf:
  /// always exact): a body that is provably farther gets a lower bound above `beyond_m` instead,
  /// without the GJK query. Two bounds are tried. First, the last answer for the same body (one in
  /// a world: the same object and broadphase proxy) less how far any point of its shape can have
  /// moved since (its origin's displacement plus the rotation's chord times the shape's reach from
  /// its origin), used while it is above beyond_m + 1 mm, a slack that covers GJK's error
  /// in the answer it starts from (a body that has not moved at all gets its last exact answer
  /// again); then the body's bounding box. Whenever the exact distance is
  /// below beyond_m it is computed and returned, the same bits as without either bound, so a running
  /// minimum kept this way is exactly the minimum over every query.
  double distance_m(const btCollisionObject& body, double beyond_m) const;
  bool empty() const { return spans_.empty(); }
  /// Queries answered so far: in all, by the motion bound, and by a GJK pass (the rest by the box).
  struct Stats {
    long queries = 0, motion_bound = 0, exact = 0;
  };
  Stats stats() const { return stats_; }

 private:
  /// The last answer for one body and where the body was then.
  struct Last {
    int proxy_id = -1;
    double distance_m = 0.0;
    bool exact = false;    ///< distance_m is the GJK's answer (not the box's lower bound)
    double reach_m = 0.0;  ///< farthest point of the shape (its local box's corners) from its origin
    double origin_W_m[3] = {0.0, 0.0, 0.0};
    double R_W[9] = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  };
  double computed_m(const btCollisionObject& body, double beyond_m) const;
  struct Span {
    Eigen::Vector3d a, b;
    std::unique_ptr<btCapsuleShapeX> shape;
  };
  std::vector<Span> spans_;
  mutable std::vector<double> bounds_;  ///< distance_m's scratch: each span's lower bound (m)
  mutable std::unordered_map<const btCollisionObject*, Last> last_;
  mutable Stats stats_;
};

}  // namespace skyprune::physics
