// A spring-damper as an implicit soft constraint row (the soft constraints of ODE and Box2D), in
// the conventions of Bullet's sequential-impulse solver for joint rows.
//
// A row with position error x (the joint coordinate from its rest position) and row speed v asks
// for the spring-damper force F = -k x - c v. Applied as a force before the step, or as Bullet's
// btGeneric6DofSpring2 spring row (the same impulse, h F, computed from the state at the start of
// the step), it is explicit: stable only while h^2 k and h c are small against the row's effective
// mass m (c h / m below about 2). Taken at the end of the step instead,
//   F = -k (x + h v') - c v'          v' the row speed after the step,
// it is implicit Euler of the spring-damper: stable for any k, c, h and m, and the same force law
// as h -> 0. Solved for v', with P = h F the row's impulse:
//   v' = -(ERP / h) x - a P,
//   ERP = h k / (h k + c),    a = 1 / (h (h k + c))    (impulse compliance, m/s per N s).
// ERP is ODE's; a is ODE's CFM = 1 / (h k + c) divided by h, because Bullet's rows carry impulses.
//
// Bullet's joint rows (btSequentialImpulseConstraintSolver::convertJoint, Bullet 3.24) take the
// CFM a constraint writes without scaling it, and iterate
//   dP = D (b - J v) - cfm P,   D = 1 / (J M^-1 J^T),
// whose fixed point is b - J v' = cfm (J M^-1 J^T) P: the row's CFM is the compliance a times
// the row's effective mass, cfm = a / (J M^-1 J^T), a pure number. The same iteration on its own
// row multiplies the error by -cfm each pass (the denominator lacks the CFM, as a contact's has
// it): it converges only for cfm < 1, and slowly near 1. A spring that soft against the body is
// one an explicit step integrates stably (cfm >= 1/2 means h^2 k + h c <= 2 m), so softRow says
// which of the two a row should be.
#pragma once

namespace skyprune::physics {

struct SoftRow {
  double erp = 0.0;       ///< Bullet's stop (or motor) ERP for the row, in [0, 1]
  double cfm = 0.0;       ///< Bullet's stop (or motor) CFM for the row, dimensionless, >= 0
  bool implicit = false;  ///< cfm <= kSoftRowMaxCfm: solve it as a soft row; else apply it explicitly
};

/// Largest CFM given to a soft row: each solver iteration then shrinks the row's error by at least
/// half (10 iterations: 1e-3 of it), and a spring softer than this is stable explicitly.
inline constexpr double kSoftRowMaxCfm = 0.5;

/// The soft row for stiffness k (N/m, >= 0) and damping c (N s/m, >= 0) at step h (s, > 0) on a
/// row whose J M^-1 J^T is inv_mass_per_kg (1/kg, > 0: the two bodies' inverse masses plus their
/// rotational terms at the row's lever arms). A row with k = c = 0 holds nothing: implicit false.
SoftRow softRow(double stiffness_Npm, double damping_Nspm, double dt_s, double inv_mass_per_kg);

}  // namespace skyprune::physics

class btGeneric6DofSpring2Constraint;

namespace skyprune::physics {

/// Holds linear axis `axis` (0..2, the row's frame A axes) of `row` at rest_m (frame B's origin
/// from frame A's, along that axis, m) with the spring-damper k (N/m), c (N s/m) for the next step
/// of dt_s: as a soft stop row when softRow says implicit, else as Bullet's spring (explicit, its
/// stability limits off: within them there). k = c = 0 frees the axis. Call before every step:
/// the row's effective mass is read from its bodies' poses now.
void holdSpringRow(btGeneric6DofSpring2Constraint& row, int axis, double rest_m, double stiffness_Npm,
                   double damping_Nspm, double dt_s);

}  // namespace skyprune::physics
