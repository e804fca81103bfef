// Kerf geometry of a circular saw crossing a round branch (docs/model.md §8).
//
// The blade plane is perpendicular to the branch axis, so in that plane the blade is a disc of radius
// R and the branch cross-section a disc of diameter D = 2 r. The feed moves the blade along the line
// joining the two centres; the cut depth s is how far the blade rim has entered the branch disc,
// measured along that line (0 <= s <= D). The engaged width w is the length of the blade rim's path
// through the wood, which for a blade much larger than the branch is the chord of the branch disc at
// depth s, and exactly is the common chord of the two circles.
#pragma once

namespace skyprune::cutting {

// Chord of a disc of diameter D at depth s from its edge: w = 2 sqrt(s (D - s)), metres.
// The large-blade limit of commonChord_m(). Returns 0 outside 0 < s < D (not touching, or through).
double engagedWidth_m(double depth_m, double diameter_m);

// Exact common chord of two circles (radii R and r, centres a distance c apart), metres:
//   w = sqrt((c + R + r)(c + R - r)(c - R + r)(R + r - c)) / c,
// the factored form of 2 sqrt(R^2 - x^2), x = (c^2 + R^2 - r^2) / (2 c), which keeps its precision
// when R >> r. Returns 0 when the circles do not cross: disjoint (c >= R + r, blade not yet in the
// wood) or one inside the other (c <= |R - r|: for the saw, the branch disc lies inside the blade
// disc, i.e. the cut is through). Radii must be > 0 and c >= 0.
// For the saw: c = R + r - s gives the chord at depth s; as R -> infinity it tends to
// engagedWidth_m(s, 2 r).
double commonChord_m(double blade_radius_m, double branch_radius_m, double center_distance_m);

// Volume removal rate V0 = b w u, m^3/s, with b the kerf, w the engaged width and u the feed speed.
// A negative feed (the blade backing out) removes nothing: returns 0.
double removalRate_m3ps(double kerf_m, double width_m, double feed_mps);

// Time to cut through a branch of diameter D at a steady feed u: T = D / u, seconds.
// +infinity for u <= 0. (4.5 cm at 3 cm/s: 1.5 s.)
double cutThroughTime_s(double diameter_m, double feed_mps);

}  // namespace skyprune::cutting
