#include "physics/saw_body.h"
#include "physics/convex_parts.h"

#include "physics/separation.h"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>

#include <cmath>
#include <stdexcept>

namespace skyprune::physics {

namespace {
btVector3 toBt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d toEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
/// The blade is 2 mm thick: Bullet's usual 2 mm skin would triple it.
constexpr double kBladeMargin_m = 0.0005;
}  // namespace

btTransform SawBody::mount_B() const {
  btTransform T;
  T.setIdentity();
  T.setOrigin(toBt(p_.centre_B_m));
  if (p_.axis_B != Eigen::Vector3d::UnitZ()) {
    // The shortest turn from z_B to the axis (about an axis in the x-y plane): a tilt about x_B
    // keeps the blade frame's x along x_B.
    const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), p_.axis_B);
    T.setRotation(btQuaternion(q.x(), q.y(), q.z(), q.w()));
  }
  return T;
}

SawBody::SawBody(World& world, const SawBodyParams& p) : world_(world), p_(p) {
  if (std::abs(p.axis_B.norm() - 1.0) > 1e-9) throw std::invalid_argument("saw body: axis_B must be a unit vector");
  shape_ = makeConvexHullCompound(assets::loadMeshFile(p.mesh_path), kBladeMargin_m);
  btRigidBody& frame = world.airframeBody();
  const btTransform T_WB = frame.getCenterOfMassTransform();
  // The blade frame in B: at the centre, axes as mounted (B's own for a level blade), turned half a
  // turn about its x if clockwise.
  btTransform T_BS = mount_B();
  if (p.clockwise) T_BS.setBasis(T_BS.getBasis() * btMatrix3x3(1, 0, 0, 0, -1, 0, 0, 0, -1));
  const btTransform T_WS = T_WB * T_BS;
  motion_ = std::make_unique<btDefaultMotionState>(T_WS);
  // A disc: spin inertia J about z, J/2 about the diameters.
  const btVector3 inertia(p.spin_inertia_kgm2 / 2.0, p.spin_inertia_kgm2 / 2.0, p.spin_inertia_kgm2);
  btRigidBody::btRigidBodyConstructionInfo info(p.mass_kg, motion_.get(), shape_.compound.get(), inertia);
  info.m_friction = 0.3;
  body_ = std::make_unique<btRigidBody>(info);
  body_->setActivationState(DISABLE_DEACTIVATION);
  body_->setFlags(BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
  body_->setLinearVelocity(frame.getVelocityInLocalPoint(T_WS.getOrigin() - T_WB.getOrigin()));
  body_->setAngularVelocity(frame.getAngularVelocity());
  world.dynamics().addRigidBody(body_.get(), collision::kBlade,
                                collision::kAll ^ collision::kBranch);
  hinge_ = std::make_unique<btHingeConstraint>(frame, *body_, toBt(p.centre_B_m), btVector3(0, 0, 0),
                                               mount_B().getBasis() * btVector3(0, 0, p.clockwise ? -1.0 : 1.0),
                                               btVector3(0, 0, 1), false);
  world.dynamics().addConstraint(hinge_.get(), true);  // no collisions between blade and airframe
  if (p.housing_radius_m > 0.0) {
    // Part of the airframe's collision shape: what the flanges and the motor housing meet, the
    // airframe meets. btCylinderShape keeps its outer size when it takes its margin.
    auto* compound = static_cast<btCompoundShape*>(frame.getCollisionShape());
    if (!compound->isCompound()) throw std::logic_error("saw housing: the airframe's shape is not a compound");
    housing_ = std::make_unique<btCylinderShapeZ>(
        btVector3(p.housing_radius_m, p.housing_radius_m, p.housing_half_height_m));
    compound->addChildShape(T_BS, housing_.get());
  }
}

SawBody::~SawBody() {
  if (housing_) static_cast<btCompoundShape*>(world_.airframeBody().getCollisionShape())->removeChildShape(housing_.get());
  world_.dynamics().removeConstraint(hinge_.get());
  world_.dynamics().removeRigidBody(body_.get());
}

double SawBody::speed_radps() const {
  const btVector3 axis = body_->getWorldTransform().getBasis().getColumn(2);
  return (body_->getAngularVelocity() - world_.airframeBody().getAngularVelocity()).dot(axis);
}

double SawBody::angle_rad() const {
  // The blade frame relative to its mount (the clockwise half turn and the spin).
  btMatrix3x3 R_BS = world_.airframeBody().getWorldTransform().getBasis().transpose() *
                     body_->getWorldTransform().getBasis();
  if (p_.axis_B != Eigen::Vector3d::UnitZ()) R_BS = mount_B().getBasis().transpose() * R_BS;
  return std::atan2(R_BS[1][0], R_BS[0][0]);
}

Eigen::Vector3d SawBody::axis_W() const { return toEigen(body_->getWorldTransform().getBasis().getColumn(2)); }
Eigen::Isometry3d SawBody::pose_W() const {
  const btTransform& T = body_->getCenterOfMassTransform();
  const btQuaternion q = T.getRotation();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
  out.translation() = toEigen(T.getOrigin());
  return out;
}

Eigen::Vector3d SawBody::centre_W() const { return toEigen(body_->getCenterOfMassPosition()); }

void SawBody::applySpinTorque(double torque_Nm) {
  const btVector3 tau = body_->getWorldTransform().getBasis().getColumn(2) * torque_Nm;
  body_->applyTorque(tau);
  world_.airframeBody().applyTorque(-tau);
}

void SawBody::applyForceAt_W(const Eigen::Vector3d& force_W_N, const Eigen::Vector3d& point_W_m) {
  body_->applyForce(toBt(force_W_N), toBt(point_W_m) - body_->getCenterOfMassPosition());
}

void SawBody::setSpeed(double speed_radps) {
  const btVector3 axis = body_->getWorldTransform().getBasis().getColumn(2);
  body_->setAngularVelocity(world_.airframeBody().getAngularVelocity() + axis * speed_radps);
}

namespace {

/// Two convex shapes touch when their margin-grown surfaces meet: GJK between their cores finds
/// them overlapping, or closer than the two margins. A GJK that fails (degenerate simplex) falls
/// back to the penetration solver.
/// `guess` starts GJK's search (the last answer's separating direction, so that a pair that moves
/// little from step to step takes an iteration or two) and is updated.
bool convexTouch(const btConvexShape* a, const btTransform& T_a, const btConvexShape* b, const btTransform& T_b,
                 btVector3& guess) {
  btGjkEpaSolver2::sResults r;
  if (guess.fuzzyZero()) guess = T_b.getOrigin() - T_a.getOrigin();
  if (btGjkEpaSolver2::Distance(a, T_a, b, T_b, guess, r)) {
    guess = r.witnesses[1] - r.witnesses[0];
    return r.distance < a->getMargin() + b->getMargin();
  }
  if (r.status == btGjkEpaSolver2::sResults::Penetrating) return true;
  return btGjkEpaSolver2::Penetration(a, T_a, b, T_b, guess, r);
}

}  // namespace

bool SawBody::touches(const btCollisionObject& other) const {
  const btTransform& T_blade = body_->getWorldTransform();
  btVector3 lo_a, hi_a, lo_b, hi_b;
  shape_.compound->getAabb(T_blade, lo_a, hi_a);
  other.getCollisionShape()->getAabb(other.getWorldTransform(), lo_b, hi_b);
  if (!TestAabbAgainstAabb2(lo_a, hi_a, lo_b, hi_b)) return false;
  bool touch = false;
  std::size_t pair = 0;
  forEachConvex(shape_.compound.get(), T_blade, [&](const btConvexShape* a, const btTransform& T_a) {
    forEachConvex(other.getCollisionShape(), other.getWorldTransform(), [&](const btConvexShape* b, const btTransform& T_b) {
      if (pair == apart_dirs_W_.size()) apart_dirs_W_.emplace_back(0.0, 0.0, 0.0);
      btVector3& apart_W = apart_dirs_W_[pair++];
      if (touch) return;
      // Apart along the last direction they were found apart in, by more than the two margins:
      // GJK would say the same (physics/separation.h).
      if (!apart_W.fuzzyZero() &&
          supportGap_m(*a, T_a, *b, T_b, apart_W) > a->getMargin() + b->getMargin() + kSeparationSlack_m) {
        return;
      }
      touch = convexTouch(a, T_a, b, T_b, gjk_guess_);
      apart_W = touch || gjk_guess_.fuzzyZero() ? btVector3(0.0, 0.0, 0.0) : gjk_guess_.normalized();
    });
  });
  return touch;
}

bool SawBody::housingTouches(const btCollisionObject& other) const {
  if (!housing_) return false;
  const btTransform T_housing = world_.airframeBody().getWorldTransform() * mount_B();
  btVector3 lo_a, hi_a, lo_b, hi_b;
  housing_->getAabb(T_housing, lo_a, hi_a);
  other.getCollisionShape()->getAabb(other.getWorldTransform(), lo_b, hi_b);
  if (!TestAabbAgainstAabb2(lo_a, hi_a, lo_b, hi_b)) return false;
  bool touch = false;
  forEachConvex(other.getCollisionShape(), other.getWorldTransform(), [&](const btConvexShape* b, const btTransform& T_b) {
    if (!touch) touch = convexTouch(housing_.get(), T_housing, b, T_b, housing_guess_);
  });
  return touch;
}

}  // namespace skyprune::physics
