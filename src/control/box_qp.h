// Box-constrained convex quadratic programme:
//   minimise 0.5 x^T H x + g^T x   subject to   lo <= x <= hi,   H symmetric positive definite.
//
// Method: projected Newton on the bounds (D. P. Bertsekas, "Projected Newton methods for
// optimization problems with simple constraints", SIAM J. Control Optim. 20(2), 1982; the same
// scheme as the control-limited iLQG box QP of Tassa, Mansard and Todorov, ICRA 2014). Each
// iteration fixes the variables held at a bound by their gradient, takes the exact Newton step of
// the remaining free block (a Cholesky solve of H_FF), and backtracks along the projection arc
// with an Armijo test. If that fails to descend, a projected-gradient step of length 1/L
// (L >= lambda_max(H), Gershgorin) is taken instead, which always decreases the objective. Once
// the active set is right the Newton step lands on the optimum, so termination is exact in a few
// iterations; a warm start from the previous tick usually needs one or two.
//
// Optimality is tested with the projected-gradient residual
//   r = || x - clamp(x - (H x + g), lo, hi) ||_inf <= tolerance * (1 + ||g||_inf),
// which is zero exactly at a KKT point.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace skyprune::control {

struct BoxQpResult {
  Eigen::VectorXd x;  // the minimiser (always within the bounds)
  int iterations;     // Newton / gradient iterations taken
  bool converged;     // residual below tolerance within max_iterations
};

// Holds H and its factorisation, for repeated solves with the same H (an MPC with fixed model).
class BoxQpSolver {
 public:
  // Throws std::invalid_argument if H is not square, not symmetric or not positive definite.
  explicit BoxQpSolver(const Eigen::MatrixXd& H);

  // Preconditions (assert): sizes match H, lo <= hi. x_warm may be empty (start from clamp(0)).
  BoxQpResult solve(const Eigen::VectorXd& g, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                    const Eigen::VectorXd& x_warm, int max_iterations = 100,
                    double tolerance = 1e-9) const;

  Eigen::Index size() const { return H_.rows(); }
  const Eigen::MatrixXd& hessian() const { return H_; }

 private:
  Eigen::MatrixXd H_;
  Eigen::LLT<Eigen::MatrixXd> llt_;  // factorisation of the full H (all variables free)
  double lipschitz_;                 // Gershgorin bound on lambda_max(H)
};

// One-shot convenience wrapper: factorises H on every call.
BoxQpResult solveBoxQp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                       const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                       const Eigen::VectorXd& x_warm, int max_iterations = 100,
                       double tolerance = 1e-9);

}  // namespace skyprune::control
