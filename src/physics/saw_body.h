// The saw blade as its own Bullet body on a hinge at the cutter-arm tip (docs/model.md sections
// 1, 2, 8). Bullet integrates its spin; the motor and every load are torques and forces applied to
// it each step, with their reactions on the airframe, so the blade's angular momentum (~0.6 N m s at
// speed) acts on the airframe through the hinge as a real gyroscope.
#pragma once

#include "physics/collision_shape.h"
#include "physics/world.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <LinearMath/btVector3.h>

#include <memory>
#include <string>
#include <vector>

class btRigidBody;
class btHingeConstraint;
class btCollisionObject;
class btDefaultMotionState;
class btCylinderShapeZ;

namespace skyprune::physics {

struct SawBodyParams {
  Eigen::Vector3d centre_B_m{0.625, 0.0, -0.12};  ///< blade centre in B
  /// The spin axis in B, unit length (precondition); the blade frame's z is along it (against it
  /// clockwise). z_B: a level blade, its frame aligned with B.
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitZ();
  double mass_kg = 0.25;                          ///< blade with its hub
  double spin_inertia_kgm2 = 6.5e-4;              ///< blade plus motor rotor, about the spin axis
  std::string mesh_path;                          ///< blade mesh in the blade frame (centre, z = axis)
  /// What surrounds the blade at its hub (flanges, arbor nut, motor housing) as collision geometry
  /// of the airframe: a cylinder about the spin axis, this radius (m; 0: none), centred on the blade
  /// plane and 2 housing_half_height_m tall. It collides with branches as any part of the airframe
  /// does, so the blade cuts no deeper than its radius minus this one.
  double housing_radius_m = 0.0;
  double housing_half_height_m = 0.01;  ///< (assumed) flanges either side of a 1.4 mm plate
  /// The blade spins clockwise seen from above: its frame is turned half a turn about its x (its
  /// z along -axis_B), so that a positive speed about its own axis is its cutting spin.
  bool clockwise = false;
};

class SawBody {
 public:
  /// Adds the blade and its hinge to the world (the airframe must exist).
  SawBody(World& world, const SawBodyParams& p);
  ~SawBody();
  SawBody(const SawBody&) = delete;
  SawBody& operator=(const SawBody&) = delete;

  /// Blade speed relative to the airframe about the spin axis, rad/s (positive: CCW from above).
  double speed_radps() const;
  /// Spin axis and blade centre in W.
  Eigen::Vector3d axis_W() const;
  Eigen::Vector3d centre_W() const;
  /// The blade frame (centre, z = spin axis, turned by the spin) in W.
  Eigen::Isometry3d pose_W() const;
  /// Blade rotation angle about its axis relative to its mount on the airframe (rendering), rad.
  double angle_rad() const;
  /// Torque about the spin axis on the blade (+) with its reaction on the airframe (-).
  void applySpinTorque(double torque_Nm);
  /// A force on the blade at a point in W (the reaction is the caller's business).
  void applyForceAt_W(const Eigen::Vector3d& force_W_N, const Eigen::Vector3d& point_W_m);
  /// Sets the blade spin (relative to the airframe), e.g. to start a run at speed.
  void setSpeed(double speed_radps);
  /// Whether the blade, as it is now, touches `other` (a body of the world): Bullet's GJK between
  /// each pair of their convex hulls (margins included, as in a contact manifold), after their
  /// bounding boxes overlap. The blade's contact with the branch: the blade itself does not collide
  /// with branches (the cutting model decides what the wood does to it).
  bool touches(const btCollisionObject& other) const;
  /// Whether the flange/housing cylinder (SawBodyParams::housing_radius_m) touches `other`, margins
  /// included; false without one.
  bool housingTouches(const btCollisionObject& other) const;
  btRigidBody& body() { return *body_; }
  const SawBodyParams& params() const { return p_; }

 private:
  /// The blade's mount in B: its centre, and the airframe's axes turned from z_B to axis_B (the
  /// identity for a level blade), before the clockwise half turn.
  btTransform mount_B() const;

  World& world_;
  SawBodyParams p_;
  CollisionShape shape_;
  std::unique_ptr<btDefaultMotionState> motion_;
  std::unique_ptr<btRigidBody> body_;
  std::unique_ptr<btHingeConstraint> hinge_;
  std::unique_ptr<btCylinderShapeZ> housing_;  ///< a child of the airframe's compound while it lives
  mutable btVector3 housing_guess_{0.0, 0.0, 0.0};
  mutable btVector3 gjk_guess_{0.0, 0.0, 0.0};  ///< touches(): where GJK starts, its last answer
  /// touches(): for each pair of hulls, in the order they are visited, the direction along which
  /// GJK last found them apart (zero: none yet). Any direction is a valid test; a recent one is a
  /// tight one.
  mutable std::vector<btVector3> apart_dirs_W_;
};

}  // namespace skyprune::physics
