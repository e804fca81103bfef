// Narrowphase for convex pairs that skips Bullet's GJK while a pair is provably too far apart to
// produce a contact.
//
// Bullet runs GJK every step for every pair of convex children whose bounding boxes overlap: the
// airframe's hulls against the branch's and the tree's, for the whole approach. Most of those calls
// end with "farther apart than the contact threshold" and add nothing. This algorithm keeps, per
// pair, a unit direction n along which the two shapes were last found apart. Each step it takes one
// support point of each shape along n (the extreme vertex, as GJK itself would find it); the gap
// between the two support planes is a lower bound on the distance between the shapes. While that
// bound exceeds the distance at which Bullet could add a contact point, with margin to spare,
// Bullet's algorithm is not called: its answer would have been "no contact point", so the manifold
// and every later step are the same bits. Otherwise Bullet's algorithm runs unchanged.
//
// Bullet has a cache of this kind (btConvexSeparatingDistanceUtil, USE_SEPDISTANCE_UTIL2), compiled
// out of its releases because the distance GJK reports is an upper bound, not a certified lower one.
// The support-plane gap used here is a lower bound by construction.
#pragma once

#include <cstdint>
#include <memory>

class btCollisionDispatcher;
class btCollisionConfiguration;
class btConvexShape;
class btTransform;
class btVector3;

namespace skyprune::physics {

/// Slack added to a contact distance before a support-plane gap counts as proof of "apart" (m).
/// The gap is exact up to rounding (about 1e-14 m at these coordinates); a micrometre leaves no doubt.
constexpr double kSeparationSlack_m = 1e-6;

/// Distance between the support planes of `a` and `b` along the unit direction `n_W` (from a toward
/// b), margins left out: a lower bound on the distance between the two cores, for any direction.
/// Two support-point searches, against a few tens for GJK.
double supportGap_m(const btConvexShape& a, const btTransform& T_Wa, const btConvexShape& b, const btTransform& T_Wb,
                    const btVector3& n_W);

/// Counts of the convex-pair narrowphase calls that went through the separation test.
struct SeparationStats {
  std::uint64_t tested = 0;   ///< calls of the convex-convex narrowphase
  std::uint64_t skipped = 0;  ///< of those, proved apart: Bullet's GJK not run
};

/// Installs the separation-testing algorithm for hull-hull, hull-box and box-hull pairs on a
/// dispatcher, for as long as it lives. It must outlive every collision algorithm the dispatcher
/// creates (declare it before the world that uses the dispatcher).
class SeparationTest {
 public:
  SeparationTest(btCollisionDispatcher& dispatcher, btCollisionConfiguration& config);
  ~SeparationTest();
  SeparationTest(const SeparationTest&) = delete;
  SeparationTest& operator=(const SeparationTest&) = delete;

  const SeparationStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skyprune::physics
