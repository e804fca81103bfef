// Extended state observer for one rotational axis (docs/model.md §4).
//
// Plant in ESO form: theta_dd = b0 * u + F(t), with b0 = 1 / J_axis (1/(kg m^2)) and F (rad/s^2)
// the lumped disturbance: inertia error, cross couplings, cutting and wind torques.
// States: z1 ~ theta (rad), z2 ~ theta_dot (rad/s), z3 ~ F (rad/s^2).
//
// Nonlinear form after J. Han, "From PID to active disturbance rejection control", IEEE TIE 2009,
// with fal() gains; linear form (fal(e) -> e) after Z. Gao, "Scaling and bandwidth-
// parameterization based controller tuning", ACC 2003. Both are discretised with forward Euler at
// the control period and run before the control law, fed with the control of the last period.
#pragma once

#include "common/config_fields.h"

#include <Eigen/Core>

namespace skyprune::control {

enum class EsoType { Nonlinear, Linear };
inline constexpr EnumNames<EsoType, 2> kEsoTypeNames{{{"nonlinear", EsoType::Nonlinear}, {"linear", EsoType::Linear}}};

/// The observers of the three axes [roll, pitch, yaw]: scenario keys `controller.eso.*`.
struct EsoConfig {
  using Type = EsoType;
  Type type = Type::Nonlinear;  ///< nonlinear (fal) | linear
  /// Observer bandwidth omega_o per axis, rad/s; keep omega_o * h <= 0.3. Yaw is lower: its z3 goes
  /// out through 1/b0 = I_zz onto the smallest torque authority, so its noise costs most there.
  Eigen::Vector3d bandwidth_radps{50.0, 50.0, 30.0};
  double alpha1 = 0.5;             ///< fal exponent of the z2 correction, (0, 1]
  double alpha2 = 0.25;            ///< fal exponent of the z3 correction, (0, 1]
  double delta = 0.01;             ///< linear band of fal, rad, > 0
  bool actuator_lag_model = true;  ///< the ESO's u is the torque after the nominal motor lag
  template <class V> void fields(V& v) {
    v.choice("type", type, kEsoTypeNames);
    v.field("actuator_lag_model", actuator_lag_model);
    v.field("bandwidth_radps", bandwidth_radps, Range::positive());
    v.field("alpha1", alpha1, Range{0.0, 1.0, true});
    v.field("alpha2", alpha2, Range{0.0, 1.0, true});
    v.field("delta", delta, Range::positive());
  }
  void validate() const { checkFields(*this, "eso"); }  ///< throws std::invalid_argument naming the key
};

// Observer gains. Linear: beta = (3 w, 3 w^2, w^3). Nonlinear: beta1 = 3 w,
// beta2 = 3 w^2 delta^(1 - alpha1), beta3 = w^3 delta^(1 - alpha2), so that inside |e| <= delta
// the nonlinear observer is exactly the linear one with all three poles at -w (docs/model.md §4).
struct EsoGains {
  double beta1, beta2, beta3;
};
/// The gains of one axis (0 roll, 1 pitch, 2 yaw).
EsoGains esoGains(const EsoConfig& config, int axis);

class Eso {
 public:
  struct Input {
    double angle_rad;  // measured angle
    double u_prev;     // control applied over the last period (N m when b0 = 1/J)
  };
  struct Output {
    double angle_rad;           // z1
    double rate_radps;          // z2
    double disturbance_radps2;  // z3
  };

  // The observer of one axis (0 roll, 1 pitch, 2 yaw). Throws std::invalid_argument if the config
  // is invalid or b0 <= 0 (b0 in 1/(kg m^2)).
  Eso(const EsoConfig& config, int axis, double b0);

  // Set the state, e.g. at take-off or after a controller switch.
  void reset(double angle_rad, double rate_radps = 0.0, double disturbance_radps2 = 0.0);

  // Change the input gain (e.g. when the allocation switches to moments about the saw contact and
  // the inertia about the pivot replaces the CoM inertia, docs/model.md §7). The state is kept, so z3
  // absorbs the mismatch transient without a bump in z1, z2.
  void setB0(double b0);  // precondition b0 > 0 (assert)
  double b0() const { return b0_; }

  // One forward-Euler step of length dt_s (> 0). The estimation error z1 - theta is wrapped to
  // (-pi, pi] and z1 is kept wrapped, so a yaw axis may cross +-pi.
  Output update(const Input& in, double dt_s);

  const Output& state() const { return z_; }
  const EsoGains& gains() const { return gains_; }

 private:
  EsoType type_;
  double alpha1_, alpha2_, delta_;
  EsoGains gains_;
  double b0_;
  double inner_slope1_, inner_slope2_;  // delta^(alpha - 1) of the two fal terms
  Output z_{0.0, 0.0, 0.0};
};

}  // namespace skyprune::control
