#include "physics/world.h"

#include <btBulletDynamicsCommon.h>

#include <cassert>

namespace skyprune::physics {

namespace {
constexpr double kGroundHalfSize_m = 1000.0;
btVector3 toBt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d toEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

World::World(const WorldParams& p) : dt_s_(1.0 / p.rate_hz) {
  collision_config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_config_.get());
  if (p.separation_test) separation_ = std::make_unique<SeparationTest>(*dispatcher_, *collision_config_);
  broadphase_ = std::make_unique<btDbvtBroadphase>();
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

void World::step() { world_->stepSimulation(dt_s_, 0, dt_s_); }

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
