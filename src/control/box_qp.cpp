#include "control/box_qp.h"

#include <cassert>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace skyprune::control {
namespace {

Eigen::VectorXd clampTo(const Eigen::VectorXd& x, const Eigen::VectorXd& lo,
                        const Eigen::VectorXd& hi) {
  return x.cwiseMax(lo).cwiseMin(hi);
}

// Armijo sufficient-decrease fraction and backtracking factor of the projected line search.
constexpr double kArmijo = 0.1;
constexpr double kBacktrack = 0.5;
constexpr int kMaxBacktracks = 30;

}  // namespace

BoxQpSolver::BoxQpSolver(const Eigen::MatrixXd& H) : H_(H) {
  if (H.rows() != H.cols() || H.rows() == 0)
    throw std::invalid_argument("box QP: H must be square and non-empty");
  const double scale = H.cwiseAbs().maxCoeff();
  if (!((H - H.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + scale)))
    throw std::invalid_argument("box QP: H must be symmetric");
  H_ = 0.5 * (H + H.transpose());
  llt_.compute(H_);
  if (llt_.info() != Eigen::Success)
    throw std::invalid_argument("box QP: H must be positive definite");
  lipschitz_ = H_.cwiseAbs().rowwise().sum().maxCoeff();
}

BoxQpResult BoxQpSolver::solve(const Eigen::VectorXd& g, const Eigen::VectorXd& lo,
                               const Eigen::VectorXd& hi, const Eigen::VectorXd& x_warm,
                               int max_iterations, double tolerance) const {
  const Eigen::Index n = H_.rows();
  assert(g.size() == n && lo.size() == n && hi.size() == n);
  assert((lo.array() <= hi.array()).all());
  assert(x_warm.size() == n || x_warm.size() == 0);

  Eigen::VectorXd x = clampTo(x_warm.size() == n ? x_warm : Eigen::VectorXd::Zero(n), lo, hi);
  const double tol = tolerance * (1.0 + g.cwiseAbs().maxCoeff());

  Eigen::VectorXd grad(n);
  Eigen::VectorXd step(n);
  std::vector<Eigen::Index> free_idx;
  free_idx.reserve(static_cast<std::size_t>(n));

  for (int it = 0; it < max_iterations; ++it) {
    grad.noalias() = H_ * x;
    grad += g;
    const double residual = (x - clampTo(x - grad, lo, hi)).cwiseAbs().maxCoeff();
    if (residual <= tol) return {x, it, true};

    // Variables held at a bound by the gradient stay fixed; the rest form the free block.
    free_idx.clear();
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool held = (x(i) <= lo(i) && grad(i) > 0.0) || (x(i) >= hi(i) && grad(i) < 0.0);
      if (!held) free_idx.push_back(i);
    }
    const auto nf = static_cast<Eigen::Index>(free_idx.size());

    step.setZero();
    if (nf == n) {
      step = -llt_.solve(grad);
    } else if (nf > 0) {
      Eigen::MatrixXd H_ff(nf, nf);
      Eigen::VectorXd g_f(nf);
      for (Eigen::Index a = 0; a < nf; ++a) {
        g_f(a) = grad(free_idx[a]);
        for (Eigen::Index b = 0; b < nf; ++b) H_ff(a, b) = H_(free_idx[a], free_idx[b]);
      }
      // A principal submatrix of an SPD matrix is SPD: the factorisation cannot fail.
      const Eigen::VectorXd p_f = -H_ff.llt().solve(g_f);
      for (Eigen::Index a = 0; a < nf; ++a) step(free_idx[a]) = p_f(a);
    }

    // Projected Armijo backtracking: f(P(x + t p)) <= f(x) + kArmijo * grad^T (P(x + t p) - x).
    bool accepted = false;
    Eigen::VectorXd x_try(n);
    if (nf > 0) {
      double t = 1.0;
      for (int k = 0; k < kMaxBacktracks; ++k, t *= kBacktrack) {
        x_try = clampTo(x + t * step, lo, hi);
        const Eigen::VectorXd d = x_try - x;
        const double gd = grad.dot(d);
        if (gd >= 0.0) continue;  // no descent along this part of the arc
        const double df = gd + 0.5 * d.dot(H_ * d);
        if (df <= kArmijo * gd) {
          accepted = true;
          break;
        }
      }
    }
    if (!accepted) {
      // Projected gradient with step 1/L: guaranteed decrease for a convex quadratic.
      x_try = clampTo(x - grad / lipschitz_, lo, hi);
    }
    x = x_try;
  }

  grad.noalias() = H_ * x;
  grad += g;
  const double residual = (x - clampTo(x - grad, lo, hi)).cwiseAbs().maxCoeff();
  return {x, max_iterations, residual <= tol};
}

BoxQpResult solveBoxQp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                       const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                       const Eigen::VectorXd& x_warm, int max_iterations, double tolerance) {
  return BoxQpSolver(H).solve(g, lo, hi, x_warm, max_iterations, tolerance);
}

}  // namespace skyprune::control
