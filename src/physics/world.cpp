#include "physics/world.h"
#include "physics/convex_parts.h"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <unordered_map>

namespace skyprune::physics {

namespace {
constexpr double kGroundHalfSize_m = 1000.0;
btVector3 toBt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d toEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

/// Where setTreePart keeps its answer: the body's second and third user indices (Bullet's default
/// -1 for both: part of no tree).
constexpr int kFree = 0, kHeld = 1;

/// Whether Bullet's narrowphase would find contact points between the two bodies now: some pair of
/// their convex pieces closer than the two margins and Bullet's contact breaking threshold.
bool wouldTouch(const btCollisionObject& a, const btCollisionObject& b) {
  bool touch = false;
  forEachConvex(a.getCollisionShape(), a.getWorldTransform(), [&](const btConvexShape* ca, const btTransform& Ta) {
    forEachConvex(b.getCollisionShape(), b.getWorldTransform(), [&](const btConvexShape* cb, const btTransform& Tb) {
      if (touch) return;
      btVector3 lo_a, hi_a, lo_b, hi_b;
      ca->getAabb(Ta, lo_a, hi_a);
      cb->getAabb(Tb, lo_b, hi_b);
      const btVector3 reach(gContactBreakingThreshold, gContactBreakingThreshold, gContactBreakingThreshold);
      if (!TestAabbAgainstAabb2(lo_a - reach, hi_a + reach, lo_b, hi_b)) return;
      btGjkEpaSolver2::sResults r;
      if (btGjkEpaSolver2::Distance(ca, Ta, cb, Tb, Tb.getOrigin() - Ta.getOrigin(), r)) {
        touch = r.distance < ca->getMargin() + cb->getMargin() + gContactBreakingThreshold;
      } else {
        touch = true;  // overlapping cores (or a degenerate simplex: taken as touching)
      }
    });
  });
  return touch;
}

/// Both bodies held, to two different trees (setTreePart).
bool heldToTwoTrees(const btCollisionObject* oa, const btCollisionObject* ob) {
  return oa->getUserIndex3() == kHeld && ob->getUserIndex3() == kHeld && oa->getUserIndex2() >= 0 &&
         ob->getUserIndex2() >= 0 && oa->getUserIndex2() != ob->getUserIndex2();
}

/// Bullet's own group and mask test; and two bodies held to different trees that touch when Bullet
/// first pairs them are no pair. Such bodies are welded to the one tree the scene's trees stand
/// for, so a contact between them where the scenario placed them (branches overlapping, a branch
/// through another's limb) is no force that exists, and n overlapping branches made n^2 contact
/// pairs to solve every step. The decision is made once per pair. Held bodies of different trees
/// whose boxes overlap without touching stay a pair as Bullet makes it: a branch the saw pushes
/// into a neighbour meets it, as before. (Skipping their narrowphase too changed how Bullet groups
/// bodies into islands, and job_three_branches at 10 kHz with it.)
struct TreeFilter : btOverlapFilterCallback {
  bool needBroadphaseCollision(btBroadphaseProxy* a, btBroadphaseProxy* b) const override {
    if ((a->m_collisionFilterGroup & b->m_collisionFilterMask) == 0 ||
        (b->m_collisionFilterGroup & a->m_collisionFilterMask) == 0) {
      return false;
    }
    const auto* oa = static_cast<const btCollisionObject*>(a->m_clientObject);
    const auto* ob = static_cast<const btCollisionObject*>(b->m_clientObject);
    if (oa == nullptr || ob == nullptr) return true;
    // Two static bodies are never dispatched (Bullet's dispatcher skips pairs of inactive bodies),
    // but their pair would be kept and walked every step: n static branches crowded together made
    // n^2 of them. A body that turns dynamic re-enters the world and is paired afresh.
    if (oa->isStaticObject() && ob->isStaticObject()) return false;
    if (!heldToTwoTrees(oa, ob)) return true;
    // The broadphase asks again whenever it meets the pair (every step for boxes that overlap):
    // the answer of the first time, by the proxies' ids.
    const auto [lo, hi] = std::minmax(a->m_uniqueId, b->m_uniqueId);
    const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(lo)) << 32) |
                              static_cast<std::uint32_t>(hi);
    const auto [it, first] = decided_.try_emplace(key, false);
    if (first) it->second = !wouldTouch(*oa, *ob);
    return it->second;
  }
  mutable std::unordered_map<std::uint64_t, bool> decided_;  ///< pair of proxy ids -> kept
};
}  // namespace

void setTreePart(btCollisionObject& body, int tree, bool held) {
  body.setUserIndex2(tree);
  body.setUserIndex3(held ? kHeld : kFree);
}

World::World(const WorldParams& p) : dt_s_(1.0 / p.rate_hz) {
  collision_config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_config_.get());
  if (p.separation_test) separation_ = std::make_unique<SeparationTest>(*dispatcher_, *collision_config_);
  tree_filter_ = std::make_unique<TreeFilter>();
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  broadphase_->getOverlappingPairCache()->setOverlapFilterCallback(tree_filter_.get());
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(),
                                                     collision_config_.get());
  world_->setGravity(btVector3(0.0, 0.0, -p.gravity_mps2));
  // Randomised solver order would break repeatability.
  world_->getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  assert(p.solver_iterations >= 1);
  world_->getSolverInfo().m_numIterations = p.solver_iterations;
  // A body allowed to sleep (only a cut-off piece: every other body disables it) sleeps once still
  // for half a second, not Bullet's 2 s. Bullet keeps this one figure for the whole process.
  gDeactivationTime = 0.5;

  // The ground is a 2 km square slab with its top face at z = 0. A bounded box rather than an
  // infinite plane: the broadphase then skips the narrowphase while the robot is in the air (an
  // infinite plane's bounding box overlaps everything, so every hull would be tested every step).
  ground_shape_ = std::make_unique<btBoxShape>(btVector3(kGroundHalfSize_m, kGroundHalfSize_m, 1.0));
  btTransform ground_pose;
  ground_pose.setIdentity();
  ground_pose.setOrigin(btVector3(0.0, 0.0, -1.0));
  ground_motion_ = std::make_unique<btDefaultMotionState>(ground_pose);
  btRigidBody::btRigidBodyConstructionInfo info(0.0, ground_motion_.get(), ground_shape_.get());
  info.m_friction = 0.8;
  info.m_restitution = 0.05;
  ground_body_ = std::make_unique<btRigidBody>(info);
  world_->addRigidBody(ground_body_.get(), collision::kStatic, collision::kAll ^ collision::kStatic);
}

World::~World() {
  if (airframe_body_) world_->removeRigidBody(airframe_body_.get());
  if (ground_body_) world_->removeRigidBody(ground_body_.get());
}

void World::addAirframe(const AirframeBodyParams& p, const BodyState& initial) {
  assert(!airframe_body_ && "one airframe per world");
  airframe_params_ = p;
  const std::vector<assets::MeshPart> parts = assets::loadMeshFile(p.mesh_path);
  bottom_m_ = -assets::meshBounds(parts).first.z() + kHullMargin_m;
  airframe_shape_ = makeConvexHullCompound(parts);

  btTransform start;
  start.setIdentity();
  start.setOrigin(toBt(initial.p_WB_m));
  start.setRotation(btQuaternion(initial.q_WB.x(), initial.q_WB.y(), initial.q_WB.z(), initial.q_WB.w()));
  airframe_motion_ = std::make_unique<btDefaultMotionState>(start);
  // Mass and inertia come from the robot config, not from the collision shape.
  btRigidBody::btRigidBodyConstructionInfo info(p.mass_kg, airframe_motion_.get(), airframe_shape_.compound.get(),
                                                toBt(p.inertia_kgm2));
  info.m_friction = 0.6;
  info.m_restitution = 0.1;
  info.m_linearDamping = 0.0;
  info.m_angularDamping = 0.0;
  airframe_body_ = std::make_unique<btRigidBody>(info);
  airframe_body_->setActivationState(DISABLE_DEACTIVATION);
  // w x J w integrated implicitly in the body frame (stable for large rates).
  airframe_body_->setFlags(BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
  airframe_body_->setLinearVelocity(toBt(initial.v_WB_W_mps));
  airframe_body_->setAngularVelocity(toBt(initial.q_WB * initial.w_WB_B_radps));
  world_->addRigidBody(airframe_body_.get(), collision::kDefault, collision::kAll);
}

BodyState World::airframeState() const {
  assert(airframe_body_);
  BodyState s;
  const btTransform& T = airframe_body_->getCenterOfMassTransform();
  s.p_WB_m = toEigen(T.getOrigin());
  const btQuaternion q = T.getRotation();
  s.q_WB = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
  s.v_WB_W_mps = toEigen(airframe_body_->getLinearVelocity());
  s.w_WB_B_radps = s.q_WB.conjugate() * toEigen(airframe_body_->getAngularVelocity());
  return s;
}

void World::applyAirframeWrench_B(const Eigen::Vector3d& F_B_N, const Eigen::Vector3d& tau_B_Nm) {
  applyAirframeWrench_B(F_B_N, tau_B_Nm, airframeState().q_WB);
}

void World::applyAirframeWrench_B(const Eigen::Vector3d& F_B_N, const Eigen::Vector3d& tau_B_Nm,
                                  const Eigen::Quaterniond& q_WB) {
  airframe_body_->applyCentralForce(toBt(q_WB * F_B_N));
  airframe_body_->applyTorque(toBt(q_WB * tau_B_Nm));
}

void World::applyAirframeForce_W(const Eigen::Vector3d& F_W_N) { airframe_body_->applyCentralForce(toBt(F_W_N)); }

void World::step() {
  for (const auto& [id, apply] : before_step_) apply();
  world_->stepSimulation(dt_s_, 0, dt_s_);
}

int World::addBeforeStep(std::function<void()> apply) {
  before_step_.emplace_back(next_before_step_id_, std::move(apply));
  return next_before_step_id_++;
}

void World::removeBeforeStep(int id) {
  std::erase_if(before_step_, [id](const auto& entry) { return entry.first == id; });
}

bool World::airframeTouchesGround() const { return touching(airframe_body_.get(), ground_body_.get(), 0.005); }

bool World::airframeTouchesOtherThanGround() const {
  return airframeTouches([](const btCollisionObject*) { return true; });
}

bool World::airframeTouches(const std::function<bool(const btCollisionObject*)>& which) const {
  const int n = dispatcher_->getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = dispatcher_->getManifoldByIndexInternal(i);
    const btCollisionObject* other = m->getBody0() == airframe_body_.get()   ? m->getBody1()
                                     : m->getBody1() == airframe_body_.get() ? m->getBody0()
                                                                             : nullptr;
    if (other == nullptr || other == ground_body_.get() || !which(other)) continue;
    for (int c = 0; c < m->getNumContacts(); ++c) {
      if (m->getContactPoint(c).getDistance() < 0.0) return true;
    }
  }
  return false;
}

SeparationStats World::separationStats() const { return separation_ ? separation_->stats() : SeparationStats{}; }

bool World::touching(const void* a, const void* b, double distance_m) const {
  const int n = dispatcher_->getNumManifolds();
  for (int i = 0; i < n; ++i) {
    const btPersistentManifold* m = dispatcher_->getManifoldByIndexInternal(i);
    const bool pair = (m->getBody0() == a && m->getBody1() == b) || (m->getBody1() == a && m->getBody0() == b);
    if (!pair) continue;
    for (int c = 0; c < m->getNumContacts(); ++c) {
      if (m->getContactPoint(c).getDistance() < distance_m) return true;
    }
  }
  return false;
}

}  // namespace skyprune::physics
