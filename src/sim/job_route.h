// Transit routes of a pruning job (pure: Eigen only). Between two targets the robot leaves its
// stand-off radially to a ring around the trunk that clears every branch, flies round the ring at a
// transit altitude and comes in radially to the next stand-off. Of the candidate routes (either way
// round, a few altitudes) the shortest whose every leg keeps clear of every obstacle is taken.
//
// Obstacles are capsules (a segment with a radius): trunk, limbs, branches and the power line's
// spans. The robot is a sphere about its CoM of the radius its collision mesh and saw reach; a leg
// is clear when its segment-to-segment distance from each capsule is at least the capsule's radius
// plus its keep distance (the robot's radius plus a margin for the tree; plus the clearance for
// the line).
#pragma once

#include <Eigen/Core>

#include <optional>
#include <utility>
#include <vector>

namespace skyprune::sim {

/// Closest distance between the point p and the segment [a, b] (m); a == b is a point.
double pointSegmentDistance_m(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
/// Closest distance between the segments [a0, a1] and [b0, b1] (m); degenerate segments allowed.
double segmentDistance_m(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& b0,
                         const Eigen::Vector3d& b1);
/// Closest distance between the segment [a, b] and a polyline (m); +inf for fewer than two points.
double polylineDistance_m(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const std::vector<Eigen::Vector3d>& line);

/// A capsule the transit keeps away from.
struct Obstacle {
  Eigen::Vector3d a_W_m, b_W_m;  ///< its axis
  double radius_m = 0.0;          ///< its surface's distance from the axis
  double keep_m = 0.0;            ///< the robot's CoM stays this far from the surface
  int owner = -1;                 ///< the target whose own part it is (its stand-off is near it), or -1
  /// What the robot's hull (hullPathClear) keeps from the surface beyond the margin: 0 for wood, the
  /// line's clearance for a span.
  double hull_keep_m = 0.0;
};

struct RouteWorld {
  Eigen::Vector2d centre_xy_m = Eigen::Vector2d::Zero();  ///< the trunk axis
  double ring_radius_m = 2.0;     ///< the transit ring about the trunk axis
  double min_altitude_m = 1.0;    ///< lowest transit altitude (CoM)
  double altitude_step_m = 1.0;   ///< transit altitudes tried above and below the ends' heights
  double arc_step_rad = 0.17;     ///< the ring is flown as chords of at most this angle
  std::vector<Obstacle> obstacles;
};

struct Route {
  bool clear = false;                 ///< a clear route was found
  std::vector<Eigen::Vector3d> points_W_m;  ///< from the start to the end
  double length_m = 0.0;
  /// Where along the route (m from its start) the robot turns to its new heading: before the first
  /// it keeps the heading it had, past the second it has the new one. Unset: it turns evenly over
  /// the whole route.
  std::optional<std::pair<double, double>> turn_m;
};

/// The shortest clear route from `from` to `to`. The first leg (radially out from `from`) may pass
/// near the parts of from_owner, the last (radially in to `to`) near those of to_owner.
Route planRoute(const RouteWorld& world, const Eigen::Vector3d& from, const Eigen::Vector3d& to, int from_owner,
                int to_owner);

/// Whether the leg [a, b] keeps clear of every obstacle but those of skip_a and skip_b.
bool legClear(const RouteWorld& world, const Eigen::Vector3d& a, const Eigen::Vector3d& b, int skip_a, int skip_b);

/// The robot's shape for the checks near a target, where the sphere of Obstacle::keep_m would
/// rule out any branch within a rotor's reach of another: each part of the collision mesh (and the
/// saw blade) as a flat disc about z_B (the rotors, the blade) or as its bounding box in B.
struct RobotHull {
  struct Part {
    bool disc = false;
    Eigen::Vector3d lo_B_m = Eigen::Vector3d::Zero(), hi_B_m = Eigen::Vector3d::Zero();  ///< the box
    Eigen::Vector3d centre_B_m = Eigen::Vector3d::Zero();  ///< the disc's (and the box's) centre
    double radius_m = 0.0, half_height_m = 0.0;            ///< the disc's
    double bound_m = 0.0;  ///< a sphere about centre_B_m that holds the part
  };
  std::vector<Part> parts;
  double radius_m = 0.0;  ///< a sphere about the CoM that holds every part
};
/// A part from its vertices in B: a disc when its extent in x and y agree within 5 % and its
/// height is under a tenth of its width (the mesh's rotor discs), else its bounding box.
RobotHull::Part hullPart(const std::vector<Eigen::Vector3d>& vertices_B_m);
/// Distance from a point in B to a part (0 inside it).
double hullPartDistance_m(const RobotHull::Part& part, const Eigen::Vector3d& p_B_m);

/// Whether the robot, yawed by yaw_rad (level) and moved through the points in order (CoM, W;
/// sampled every step_m along each leg), keeps every part at least margin_m (plus the obstacle's
/// hull_keep_m) from the surface of every obstacle but those of skip_owner.
bool hullPathClear(const RouteWorld& world, const RobotHull& hull, const std::vector<Eigen::Vector3d>& path_W_m,
                   double yaw_rad, int skip_owner, double margin_m, double step_m = 0.05);

/// A route flown at a constant speed: where the reference is s metres along it.
struct RoutePoint {
  Eigen::Vector3d p_W_m, v_W_mps;
  double fraction = 1.0;  ///< of the route's length, in [0, 1]
};
RoutePoint pointAlong(const Route& route, double s_m, double speed_mps);

/// Distance along a route of length_m and the speed there, t_s after setting off from rest, for a
/// trapezoidal speed profile (accelerate at accel_mps2 to speed_mps, cruise, brake to rest at the end).
std::pair<double, double> trapezoid(double length_m, double speed_mps, double accel_mps2, double t_s);

}  // namespace skyprune::sim
