#include "physics/separation.h"

#include <btBulletCollisionCommon.h>
#include <BulletCollision/CollisionDispatch/btConvexConvexAlgorithm.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>
#include <LinearMath/btPoolAllocator.h>

#include <array>
#include <new>

namespace skyprune::physics {

namespace {

/// Calls to wait before looking for a new direction after a search that did not prove the pair
/// apart (a pair that stays close would otherwise pay a full GJK on top of Bullet's every step).
constexpr int kRetryAfterCalls = 8;

/// The direction from a to b between their closest points (GJK run to convergence, no distance
/// limit). False when GJK finds no separation.
bool separatingDirection(const btConvexShape& a, const btTransform& T_Wa, const btConvexShape& b,
                         const btTransform& T_Wb, btVector3& n_W) {
  struct Closest : btDiscreteCollisionDetectorInterface::Result {
    btVector3 normal_on_b_W{0.0, 0.0, 0.0};
    double distance_m = 0.0;
    bool found = false;
    void setShapeIdentifiersA(int, int) override {}
    void setShapeIdentifiersB(int, int) override {}
    void addContactPoint(const btVector3& normal_on_b, const btVector3&, btScalar distance) override {
      normal_on_b_W = normal_on_b;
      distance_m = distance;
      found = true;
    }
  };
  btVoronoiSimplexSolver simplex;
  btGjkPairDetector gjk(&a, &b, &simplex, nullptr);
  btDiscreteCollisionDetectorInterface::ClosestPointInput input;
  input.m_transformA = T_Wa;
  input.m_transformB = T_Wb;
  input.m_maximumDistanceSquared = BT_LARGE_FLOAT;
  Closest closest;
  gjk.getClosestPoints(input, closest, nullptr);
  if (!closest.found || !(closest.distance_m > 0.0) || closest.normal_on_b_W.fuzzyZero()) return false;
  n_W = -closest.normal_on_b_W.normalized();  // Bullet's normal points from b to a
  return true;
}

/// Bullet's convex-convex algorithm behind the separation test.
class SeparationTestingAlgorithm final : public btConvexConvexAlgorithm {
 public:
  SeparationTestingAlgorithm(const btCollisionAlgorithmConstructionInfo& ci, const btCollisionObjectWrapper* a,
                             const btCollisionObjectWrapper* b, const btConvexConvexAlgorithm::CreateFunc& bullet,
                             SeparationStats& stats)
      : btConvexConvexAlgorithm(ci.m_manifold, ci, a, b, bullet.m_pdSolver, bullet.m_numPerturbationIterations,
                                bullet.m_minimumPointsPerturbationThreshold),
        stats_(stats) {}

  void processCollision(const btCollisionObjectWrapper* a, const btCollisionObjectWrapper* b,
                        const btDispatcherInfo& info, btManifoldResult* out) override {
    ++stats_.tested;
    if (provedApart(a, b, *out)) {
      ++stats_.skipped;
      return;
    }
    btConvexConvexAlgorithm::processCollision(a, b, info, out);
  }

 private:
  /// True when Bullet's algorithm, called now, would add no point and change nothing. The first
  /// call always goes to Bullet (it creates the manifold, in the order the world relies on), and so
  /// does every call while the manifold holds points (Bullet refreshes them).
  bool provedApart(const btCollisionObjectWrapper* a, const btCollisionObjectWrapper* b, const btManifoldResult& out) {
    const btPersistentManifold* manifold = getManifold();
    if (manifold == nullptr || manifold->getNumContacts() != 0) return false;
    const auto& shape_a = *static_cast<const btConvexShape*>(a->getCollisionShape());
    const auto& shape_b = *static_cast<const btConvexShape*>(b->getCollisionShape());
    const btTransform& T_Wa = a->getWorldTransform();
    const btTransform& T_Wb = b->getWorldTransform();
    // GJK adds a point when the cores are closer than the margins plus this distance; the reported
    // distance already has the margins taken off, so count them twice to be safe either way.
    const double contact_m = 2.0 * (shape_a.getMargin() + shape_b.getMargin()) +
                             manifold->getContactBreakingThreshold() + out.m_closestPointDistanceThreshold + kSeparationSlack_m;
    if (has_direction_ && supportGap_m(shape_a, T_Wa, shape_b, T_Wb, n_W_) > contact_m) return true;
    if (wait_calls_ > 0) {
      --wait_calls_;
      return false;
    }
    has_direction_ = separatingDirection(shape_a, T_Wa, shape_b, T_Wb, n_W_);
    if (has_direction_ && supportGap_m(shape_a, T_Wa, shape_b, T_Wb, n_W_) > contact_m) return true;
    wait_calls_ = kRetryAfterCalls;
    return false;
  }

  SeparationStats& stats_;
  btVector3 n_W_{0.0, 0.0, 0.0};
  bool has_direction_ = false;
  int wait_calls_ = 0;
};

struct SeparationCreateFunc final : btCollisionAlgorithmCreateFunc {
  SeparationCreateFunc(const btConvexConvexAlgorithm::CreateFunc& b, SeparationStats& s, bool fits_pool)
      : bullet(b), stats(s), pooled(fits_pool) {}
  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& ci,
                                                 const btCollisionObjectWrapper* a,
                                                 const btCollisionObjectWrapper* b) override {
    // The dispatcher frees pool and heap blocks alike (btCollisionDispatcher::freeCollisionAlgorithm).
    void* mem = pooled ? ci.m_dispatcher1->allocateCollisionAlgorithm(sizeof(SeparationTestingAlgorithm))
                       : btAlignedAlloc(sizeof(SeparationTestingAlgorithm), 16);
    return new (mem) SeparationTestingAlgorithm(ci, a, b, bullet, stats);
  }
  const btConvexConvexAlgorithm::CreateFunc& bullet;
  SeparationStats& stats;
  bool pooled;
};

}  // namespace

double supportGap_m(const btConvexShape& a, const btTransform& T_Wa, const btConvexShape& b, const btTransform& T_Wb,
                    const btVector3& n_W) {
  // v * M is M^T v in Bullet: the direction in each shape's own frame.
  const btVector3 far_a_W = T_Wa * a.localGetSupportingVertexWithoutMargin(n_W * T_Wa.getBasis());
  const btVector3 near_b_W = T_Wb * b.localGetSupportingVertexWithoutMargin(-n_W * T_Wb.getBasis());
  return (near_b_W - far_a_W).dot(n_W);
}

struct SeparationTest::Impl {
  SeparationStats stats;
  std::unique_ptr<SeparationCreateFunc> create;
};

SeparationTest::SeparationTest(btCollisionDispatcher& dispatcher, btCollisionConfiguration& config)
    : impl_(std::make_unique<Impl>()) {
  // Bullet's own convex-convex create function: its penetration solver and perturbation settings
  // carry over unchanged.
  btCollisionAlgorithmCreateFunc* bullet = config.getCollisionAlgorithmCreateFunc(CONVEX_HULL_SHAPE_PROXYTYPE,
                                                                                  CONVEX_HULL_SHAPE_PROXYTYPE);
  const bool fits_pool = config.getCollisionAlgorithmPool()->getElementSize() >=
                         static_cast<int>(sizeof(SeparationTestingAlgorithm));
  impl_->create = std::make_unique<SeparationCreateFunc>(*static_cast<btConvexConvexAlgorithm::CreateFunc*>(bullet),
                                                         impl_->stats, fits_pool);
  constexpr std::array<int, 2> kTypes{CONVEX_HULL_SHAPE_PROXYTYPE, BOX_SHAPE_PROXYTYPE};
  for (const int i : kTypes) {
    for (const int j : kTypes) {
      // Only where Bullet itself would use its convex-convex algorithm (box-box has its own).
      if (config.getCollisionAlgorithmCreateFunc(i, j) != bullet) continue;
      dispatcher.registerCollisionCreateFunc(i, j, impl_->create.get());
    }
  }
}

SeparationTest::~SeparationTest() = default;

const SeparationStats& SeparationTest::stats() const { return impl_->stats; }

}  // namespace skyprune::physics
