#include "physics/soft_row.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/ConstraintSolver/btGeneric6DofSpring2Constraint.h>

#include <cassert>

namespace skyprune::physics {

SoftRow softRow(double stiffness_Npm, double damping_Nspm, double dt_s, double inv_mass_per_kg) {
  assert(stiffness_Npm >= 0.0 && damping_Nspm >= 0.0 && dt_s > 0.0 && inv_mass_per_kg > 0.0);
  SoftRow r;
  const double hk_plus_c = dt_s * stiffness_Npm + damping_Nspm;  // N s/m
  if (hk_plus_c <= 0.0) return r;
  r.erp = dt_s * stiffness_Npm / hk_plus_c;
  const double compliance = 1.0 / (dt_s * hk_plus_c);  // m/s per N s
  r.cfm = compliance / inv_mass_per_kg;
  r.implicit = r.cfm <= kSoftRowMaxCfm;
  return r;
}

void holdSpringRow(btGeneric6DofSpring2Constraint& row, int axis, double rest_m, double stiffness_Npm,
                   double damping_Nspm, double dt_s) {
  assert(axis >= 0 && axis < 3);
  const btRigidBody& a = row.getRigidBodyA();
  const btRigidBody& b = row.getRigidBodyB();
  // J M^-1 J^T of the row as btGeneric6DofSpring2Constraint::calculateJacobi builds it: along frame
  // A's axis, at each frame's origin.
  const btVector3 n = a.getCenterOfMassTransform().getBasis() * row.getFrameOffsetA().getBasis().getColumn(axis);
  const btVector3 r_a = a.getCenterOfMassTransform().getBasis() * row.getFrameOffsetA().getOrigin();
  const btVector3 r_b = b.getCenterOfMassTransform().getBasis() * row.getFrameOffsetB().getOrigin();
  const btVector3 t_a = r_a.cross(n), t_b = r_b.cross(n);
  const double inv_mass_per_kg = a.getInvMass() + t_a.dot(a.getInvInertiaTensorWorld() * t_a) + b.getInvMass() +
                                 t_b.dot(b.getInvInertiaTensorWorld() * t_b);
  const SoftRow soft = inv_mass_per_kg > 0.0 ? softRow(stiffness_Npm, damping_Nspm, dt_s, inv_mass_per_kg) : SoftRow{};
  if (soft.implicit) {
    row.enableSpring(axis, false);
    row.setLimit(axis, rest_m, rest_m);
    row.setParam(BT_CONSTRAINT_STOP_ERP, soft.erp, axis);
    row.setParam(BT_CONSTRAINT_STOP_CFM, soft.cfm, axis);
  } else {
    row.setLimit(axis, 1.0, -1.0);  // lower > upper: free
    row.enableSpring(axis, stiffness_Npm > 0.0 || damping_Nspm > 0.0);
    row.setStiffness(axis, stiffness_Npm, false);
    row.setDamping(axis, damping_Nspm, false);
    row.setEquilibriumPoint(axis, rest_m);
  }
}

}  // namespace skyprune::physics
