// Box-constrained QP solver: exact unconstrained solution, KKT conditions on random problems,
// warm starts, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "control/box_qp.h"

namespace skyprune::control {
namespace {

Eigen::MatrixXd randomSpd(std::mt19937& rng, Eigen::Index n, double min_eig) {
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) A(i, j) = nd(rng);
  return A.transpose() * A / static_cast<double>(n) +
         min_eig * Eigen::MatrixXd::Identity(n, n);
}

Eigen::VectorXd randomVector(std::mt19937& rng, Eigen::Index n, double scale) {
  std::normal_distribution<double> nd(0.0, scale);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = nd(rng);
  return v;
}

// Largest violation of the KKT conditions of the box QP at x: stationarity of the free
// components, sign of the multipliers at the bounds, feasibility.
double kktViolation(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& lo,
                    const Eigen::VectorXd& hi, const Eigen::VectorXd& x) {
  const Eigen::VectorXd grad = H * x + g;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    worst = std::max({worst, lo(i) - x(i), x(i) - hi(i)});
    if (x(i) <= lo(i) && x(i) >= hi(i)) continue;   // fixed variable: any multiplier
    if (x(i) <= lo(i)) worst = std::max(worst, -grad(i));  // needs grad >= 0
    else if (x(i) >= hi(i)) worst = std::max(worst, grad(i));  // needs grad <= 0
    else worst = std::max(worst, std::abs(grad(i)));
  }
  return worst;
}

TEST(BoxQp, UnconstrainedEqualsNewtonSolution) {
  constexpr double kTol = 1e-9;  // the Newton step is exact: only round-off on O(1) data
  std::mt19937 rng(7);
  const double inf = std::numeric_limits<double>::infinity();
  for (Eigen::Index n : {1, 5, 30, 60}) {
    SCOPED_TRACE(testing::Message() << "n = " << n);
    const Eigen::MatrixXd H = randomSpd(rng, n, 0.5);
    const Eigen::VectorXd g = randomVector(rng, n, 1.0);
    const BoxQpResult r = solveBoxQp(H, g, Eigen::VectorXd::Constant(n, -inf),
                                     Eigen::VectorXd::Constant(n, inf), Eigen::VectorXd());
    const Eigen::VectorXd x_star = H.ldlt().solve(-g);
    EXPECT_TRUE(r.converged);
    EXPECT_LE((r.x - x_star).cwiseAbs().maxCoeff(), kTol);
    EXPECT_LE(r.iterations, 2);  // one Newton step, one optimality check
  }
}

TEST(BoxQp, ConstrainedRandomProblemsSatisfyKkt) {
  // Stationarity residual relative to the problem scale (|g| ~ 1 .. 10, H well scaled).
  constexpr double kKktTol = 1e-8;
  std::mt19937 rng(20190807);
  std::uniform_int_distribution<int> size_dist(1, 60);
  std::uniform_real_distribution<double> width(0.0, 2.0), cond(1e-3, 1.0), unit(0.0, 1.0);
  for (int trial = 0; trial < 150; ++trial) {
    const Eigen::Index n = size_dist(rng);
    const double min_eig = cond(rng);
    const Eigen::MatrixXd H = randomSpd(rng, n, min_eig);
    const Eigen::VectorXd g = randomVector(rng, n, 5.0);
    Eigen::VectorXd lo = randomVector(rng, n, 1.0);
    Eigen::VectorXd hi(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      hi(i) = lo(i) + (unit(rng) < 0.05 ? 0.0 : width(rng));  // a few fixed variables
      if (unit(rng) < 0.1) lo(i) = -std::numeric_limits<double>::infinity();
    }
    const Eigen::VectorXd warm = trial % 2 ? randomVector(rng, n, 2.0) : Eigen::VectorXd();
    SCOPED_TRACE(testing::Message() << "trial " << trial << ", n = " << n
                                    << ", min_eig = " << min_eig << ", warm = " << (trial % 2));
    const BoxQpResult r = solveBoxQp(H, g, lo, hi, warm);
    EXPECT_TRUE(r.converged) << "iterations " << r.iterations;
    EXPECT_LE(kktViolation(H, g, lo, hi, r.x), kKktTol * (1.0 + g.cwiseAbs().maxCoeff()));
  }
}

TEST(BoxQp, WarmStartFromNeighbouringSolutionIsCheap) {
  // The MPC use: the same H each tick and a slowly changing g.
  constexpr int kWarmIterationBudget = 4;
  std::mt19937 rng(5);
  const Eigen::Index n = 40;
  const BoxQpSolver solver(randomSpd(rng, n, 0.1));
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, -0.5);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(n, 0.5);
  Eigen::VectorXd g = randomVector(rng, n, 2.0);
  BoxQpResult r = solver.solve(g, lo, hi, Eigen::VectorXd());
  ASSERT_TRUE(r.converged);
  int worst = 0;
  for (int tick = 0; tick < 50; ++tick) {
    g += randomVector(rng, n, 0.01);
    r = solver.solve(g, lo, hi, r.x);
    ASSERT_TRUE(r.converged) << "tick " << tick;
    worst = std::max(worst, r.iterations);
  }
  EXPECT_LE(worst, kWarmIterationBudget);
}

TEST(BoxQp, IllConditionedProblemConverges) {
  constexpr double kKktTol = 1e-7;
  Eigen::MatrixXd H(3, 3);
  H << 1e6, 999.0, 0.0, 999.0, 1.0, 0.0, 0.0, 0.0, 1e-3;  // condition number ~ 1e9
  const Eigen::Vector3d g(1.0, -2.0, 0.5);
  const Eigen::Vector3d lo(-1.0, -1.0, -1.0), hi(1.0, 1.0, 1.0);
  const BoxQpResult r = solveBoxQp(H, g, lo, hi, Eigen::VectorXd());
  EXPECT_TRUE(r.converged);
  EXPECT_LE(kktViolation(H, g, lo, hi, r.x), kKktTol * 2.0);
}

TEST(BoxQp, RejectsIndefiniteHessian) {
  Eigen::MatrixXd H(2, 2);
  H << 1.0, 2.0, 2.0, 1.0;
  EXPECT_THROW(BoxQpSolver{H}, std::invalid_argument);
  Eigen::MatrixXd asym(2, 2);
  asym << 1.0, 0.5, 0.0, 1.0;
  EXPECT_THROW(BoxQpSolver{asym}, std::invalid_argument);
}

}  // namespace
}  // namespace skyprune::control
