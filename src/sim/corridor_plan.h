// Clearing a line's corridor, the plan (pure: Eigen only; mission.type clear_corridor,
// sim/missions/clear_corridor.h flies it). A branch is a tapered capsule about its axis; the
// corridor is every point within a clearance of a span of the line (a polyline). Along the axis the
// surface's distance from one span, d(s) - r(s), is convex in s (a point-to-segment distance less a
// linear radius), so each span's intrusion is one interval found by bisection about the minimum.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace skyprune::sim {

/// A branch as the plan sees it: its axis from base to tip, in W, and its diameters (linear taper).
struct BranchAxis {
  Eigen::Vector3d base_W_m = Eigen::Vector3d::Zero(), tip_W_m = Eigen::Vector3d::UnitZ();
  double base_diameter_m = 0.03, tip_diameter_m = 0.01;
  double length_m() const { return (tip_W_m - base_W_m).norm(); }
  Eigen::Vector3d at_W_m(double s_m) const;
  double diameterAt_m(double s_m) const;
};

/// The surface's gap to the line at s along the axis: the axis point's distance to the nearest span
/// less the branch's radius there (m; negative: the line passes through the wood).
double surfaceGap_m(const BranchAxis& b, const std::vector<Eigen::Vector3d>& line, double s_m);

/// Where a branch is inside the clearance.
struct Intrusion {
  bool intrudes = false;
  double enter_m = 0.0, exit_m = 0.0;  ///< along the axis from the base: the first and last point inside
  double inside_m = 0.0;               ///< the longest run of the axis inside
  double deepest_m = 0.0;              ///< along the axis: the point closest to the line
  double min_gap_m = 0.0;              ///< its surface's gap to the line there
};
/// The part of b within clearance_m of the line (tolerance 1e-9 m along the axis).
Intrusion intrusion(const BranchAxis& b, const std::vector<Eigen::Vector3d>& line, double clearance_m);

/// The saw's limits as the plan applies them: a branch thicker at the cut is not attempted.
struct SawCapacity {
  double depth_m = 0.047;  ///< the blade's reach into the wood (blade radius less the flange's)
  /// The thickest branch whose full-width cut the motor's power carries at the approach speed:
  /// P at the current limit / (K b u) (the blade's flywheel, which carries a little more, not counted).
  double power_diameter_m = 0.045;
};

/// The plan's rules for a cut point.
struct CutRules {
  double clearance_m = 2.0;   ///< corridor.clearance_m
  double margin_m = 0.2;      ///< corridor.cut_margin_m
  double stub_m = 0.1;        ///< corridor.stub_m
  SawCapacity saw;
};

/// A cut point on an intruding branch, or why there is none.
struct CutChoice {
  bool ok = false;
  double along_m = 0.0;       ///< from the base
  double diameter_m = 0.0;    ///< of the wood there
  std::string reason;         ///< empty when ok: corridor_at_parent | within_stub | beyond_saw_depth | beyond_saw_power
};
/// The cut nearest the tip whose stump [0, along] keeps out of clearance + margin: at the first
/// point (from the base) where the surface comes within clearance + margin of the line. At least
/// stub_m of the branch must stand from its parent, and the saw's depth and power must take the
/// diameter there.
CutChoice chooseCut(const BranchAxis& b, const std::vector<Eigen::Vector3d>& line, const CutRules& rules);

/// The piece beyond a cut as it falls: its centre of mass drops straight down to the ground while
/// the piece may turn any way about it, so it sweeps a sphere of the radius of its farthest end (plus
/// its half-diameter) down that vertical.
struct FallPath {
  Eigen::Vector3d com_W_m, ground_W_m;  ///< the drop's top and bottom
  double sweep_radius_m = 0.0;
  double line_gap_m = 0.0;              ///< the swept volume's closest approach to the line
};
FallPath fallPath(const BranchAxis& b, double cut_along_m, const std::vector<Eigen::Vector3d>& line, double ground_z_m);

/// "Cut it shorter first": when the piece beyond a cut would fall through the line's clearance, an
/// outer cut first (its piece, beyond it, falls clear), then the planned cut (its piece, now only
/// the part between the two cuts, falls clear too).
struct TwoCuts {
  bool ok = false;
  double outer_along_m = 0.0;        ///< from the base, beyond inner_along_m
  FallPath outer_fall, inner_fall;   ///< the outer piece's drop; the piece between the cuts'
};
/// The outer cut, tried every step_m from the inner cut out to the tip, whose worse fall keeps the
/// most from the line (at least clearance_m; ok false when none does).
TwoCuts planTwoCuts(const BranchAxis& b, double inner_along_m, const std::vector<Eigen::Vector3d>& line,
                    double ground_z_m, double clearance_m, double step_m = 0.02);

/// Ordering from the outside in ("shaved head"): the indices of the points sorted by horizontal
/// distance from the trunk axis, farthest first; ties (within 1 mm) the higher first, then by index.
std::vector<int> outsideInOrder(const std::vector<Eigen::Vector3d>& cut_points_W_m, const Eigen::Vector2d& trunk_xy_m);

}  // namespace skyprune::sim
