// Linear MPC baseline for one rotational axis (docs/model.md §6).
//
// Model: the double integrator J theta_dd = u, state x = [theta (rad), theta_dot (rad/s)], input u
// (torque, N m), discretised with zero-order hold at the control period T:
//   x+ = A x + B u,  A = [[1, T], [0, 1]],  B = [T^2/(2J), T/J].
// Cost over N = round(horizon_s / T) steps, with the reference r = [theta_ref, theta_dot_ref] held
// constant over the horizon:
//   sum_{k=1}^{N-1} (x_k - r)^T Q (x_k - r) + (x_N - r)^T P (x_N - r) + sum_{k=0}^{N-1} R u_k^2,
// Q = diag(q_angle, q_rate). The terminal weight P is the stabilising solution of the discrete
// algebraic Riccati equation for (A, B, Q, R): the unconstrained MPC then equals the infinite-
// horizon LQR, and the short horizon only matters while the torque bounds are active.
// The states are eliminated ("condensed" form), leaving a box QP in U = [u_0 .. u_{N-1}] with
// u_min <= u_k <= u_max, solved each tick by BoxQpSolver, warm-started from the previous solution
// shifted by one step. The model has no disturbance estimate (which is the point of the baseline).
#pragma once

#include "common/config_fields.h"

#include <Eigen/Core>

#include "control/box_qp.h"

namespace skyprune::control {

/// Scenario keys `controller.mpc.*` (the same for the three axes).
struct MpcConfig {
  double horizon_s = 0.12;   ///< prediction horizon, s (> 0)
  double q_angle = 2000.0;   ///< weight on angle error, 1/rad^2 (> 0)
  double q_rate = 100.0;     ///< weight on rate error, s^2/rad^2 (>= 0); 100 damps the motor lag the model omits
  double r = 0.01;           ///< weight on torque, 1/(N m)^2 (> 0)
  template <class V> void fields(V& v) {
    v.field("horizon_s", horizon_s, Range::positive());
    v.field("q_angle", q_angle, Range::positive());
    v.field("q_rate", q_rate, Range::nonNegative());
    v.field("r", r, Range::positive());
  }
  void validate() const { checkFields(*this, "mpc"); }  ///< throws std::invalid_argument naming the key
};

class MpcAxis {
 public:
  struct Input {
    double angle_rad, rate_radps, angle_ref_rad, rate_ref_radps;
  };
  struct Output {
    double u;           // torque to apply now (first move), N m
    int qp_iterations;  // box QP iterations this tick
    bool converged;     // box QP reached its tolerance
  };

  // step_s: control period T (> 0); N = max(1, round(horizon_s / step_s)).
  // Throws std::invalid_argument on a bad config, inertia <= 0, step_s <= 0 or u_min >= u_max.
  MpcAxis(const MpcConfig& c, double inertia_kgm2, double step_s, double u_min, double u_max);

  // The angle error theta - theta_ref is wrapped to (-pi, pi] before it enters the prediction.
  Output update(const Input& in);

  int horizonSteps() const { return horizon_; }
  const MpcConfig& config() const { return config_; }
  double uMin() const { return u_min_; }
  double uMax() const { return u_max_; }
  void reset() { u_prev_.setZero(); }

  // Exposed for tests and telemetry.
  const Eigen::Matrix2d& terminalWeight() const { return P_; }
  const Eigen::MatrixXd& hessian() const { return solver_.hessian(); }

 private:
  struct Condensed {
    Eigen::Matrix2d P;
    Eigen::MatrixXd H, F, Gr;
  };
  static Condensed condense(const MpcConfig& c, double inertia_kgm2, double step_s, int horizon);
  MpcAxis(const MpcConfig& c, int horizon, double inertia_kgm2, double step_s, double u_min,
          double u_max);
  MpcAxis(const MpcConfig& c, int horizon, double u_min, double u_max, Condensed&& m);

  MpcConfig config_;
  int horizon_;
  double u_min_, u_max_;
  Eigen::Matrix2d P_;
  // Gradient of the condensed QP: g = F x0 - Gr r (x0 the current state, r the reference).
  Eigen::MatrixXd F_;   // N x 2
  Eigen::MatrixXd Gr_;  // N x 2
  BoxQpSolver solver_;
  Eigen::VectorXd lo_, hi_, u_prev_;
};

}  // namespace skyprune::control
