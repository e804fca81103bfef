// PX4-style cascaded attitude controller, the second baseline of docs/model.md §6.
//
// Outer loop: quaternion attitude P with reduced-attitude (tilt) priority and a yaw weight, as in
// PX4 src/modules/mc_att_control/AttitudeControl (after D. Brescianini, M. Hehn and R. D'Andrea,
// "Nonlinear quadrocopter attitude control", ETH Zurich tech. report, 2013). Inner loop: body-rate
// PID with feed-forward as in PX4 src/lib/rate_control, D on the low-pass-filtered derivative of
// the measured rate, integrator anti-windup from the allocator's unallocated torque.
//
// Frames: q_WB rotates body (FLU) vectors into the world (z up); rates are body rates w_WB_B.
// The algorithm is frame-agnostic (PX4 runs it in FRD/NED with the same formulas).
// PX4 torques are normalised (1 = full authority); Px4RatePid multiplies by the per-axis torque
// authority to return N m, and the integrator limit is in normalised units as in PX4.
#pragma once

#include "common/config_fields.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skyprune::control {

/// Scenario keys `controller.pid.*`. Torques are normalised (1 = full authority).
struct Px4PidConfig {
  Eigen::Vector3d attitude_p{6.5, 6.5, 2.8};  ///< 1/s (roll, pitch, yaw); MC_ROLL_P etc.
  double yaw_weight = 0.4;                    ///< (0, 1]: share of yaw in the full attitude error
  Eigen::Vector3d rate_p{0.45, 0.45, 2.0};    ///< normalised torque per rad/s
  Eigen::Vector3d rate_i{0.3, 0.3, 0.5};      ///< normalised torque per rad
  Eigen::Vector3d rate_d{0.01, 0.01, 0.0};    ///< normalised torque per rad/s^2
  Eigen::Vector3d rate_ff{0, 0, 0};           ///< normalised torque per rad/s of setpoint
  Eigen::Vector3d integrator_limit{0.3, 0.3, 0.3};  ///< normalised, >= 0
  Eigen::Vector3d rate_max_radps{3.8, 3.8, 3.5};    ///< rate setpoint limit, > 0
  double d_cutoff_hz = 30.0;  ///< cutoff of the first-order low-pass on the rate derivative, > 0
  template <class V> void fields(V& v) {
    v.field("attitude_p", attitude_p, Range::nonNegative());
    v.field("yaw_weight", yaw_weight, Range{0.0, 1.0, true});
    v.field("rate_p", rate_p, Range::nonNegative());
    v.field("rate_i", rate_i, Range::nonNegative());
    v.field("rate_d", rate_d, Range::nonNegative());
    v.field("rate_ff", rate_ff, Range::nonNegative());
    v.field("integrator_limit", integrator_limit, Range::nonNegative());
    v.field("rate_max_radps", rate_max_radps, Range::positive());
    v.field("d_cutoff_hz", d_cutoff_hz, Range::positive());
  }
  void validate() const { checkFields(*this, "pid"); }  ///< throws std::invalid_argument naming the key
};

// Quaternion attitude P (PX4 AttitudeControl::update, without the yaw-rate feed-forward):
//  1. the reduced attitude q_red turns the current thrust axis onto the desired one by the
//     shortest rotation, so tilt errors are corrected first;
//  2. the remaining yaw rotation from q_red to q_ref is scaled by yaw_weight;
//  3. the error quaternion q_e = q^-1 q_cmd gives e = 2 sign(w_e) [x_e, y_e, z_e] (body frame);
//  4. rate_sp = attitude_p (yaw gain divided by yaw_weight, which restores the nominal yaw gain
//     for small errors) times e, clamped to rate_max_radps.
class Px4AttitudeP {
 public:
  explicit Px4AttitudeP(const Px4PidConfig& c);  // throws std::invalid_argument on a bad config
  // Returns the body rate setpoint, rad/s (FLU body frame).
  Eigen::Vector3d update(const Eigen::Quaterniond& q_WB, const Eigen::Quaterniond& q_WB_ref) const;

 private:
  Eigen::Vector3d gain_;  // attitude_p with the yaw compensation applied
  double yaw_weight_;
  Eigen::Vector3d rate_max_radps_;
};

// Body-rate PID (PX4 RateControl::update):
//   tau_n = P (w_sp - w) + I - D dw_f/dt + FF w_sp,     tau_Nm = tau_n .* torque_authority_Nm
// The D term opposes the filtered measured angular acceleration (docs/model.md §6's "D w_dot_f" with
// the damping sign of PX4): it acts on the measurement only, so setpoint steps do not kick.
// Integrator: I += i_factor * rate_i * e * dt, clamped to +-integrator_limit, with PX4's
// i_factor = max(0, 1 - (e / 400 deg/s)^2); in an axis where the allocator left torque unallocated
// last tick, the error is cut to the sign that unwinds the saturation (positive unallocated torque
// = positive saturation: only e <= 0 is integrated).
class Px4RatePid {
 public:
  // torque_authority_Nm > 0 per axis (throws std::invalid_argument otherwise).
  Px4RatePid(const Px4PidConfig& c, const Eigen::Vector3d& torque_authority_Nm);

  struct Input {
    Eigen::Vector3d rate_radps;             // measured body rate
    Eigen::Vector3d rate_sp_radps;          // body rate setpoint
    Eigen::Vector3d unallocated_torque_Nm;  // last tick's requested minus achieved torque
  };

  // Returns the body torque, N m. dt_s > 0.
  Eigen::Vector3d update(const Input& in, double dt_s);
  void reset();

  const Eigen::Vector3d& integrator() const { return integral_; }  // normalised
  const Eigen::Vector3d& filteredRateDerivative() const { return rate_dot_f_; }

 private:
  Px4PidConfig config_;
  Eigen::Vector3d authority_Nm_;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_dot_f_ = Eigen::Vector3d::Zero();
  bool have_prev_ = false;
};

}  // namespace skyprune::control
