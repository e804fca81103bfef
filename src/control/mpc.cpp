#include "control/mpc.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "common/config_check.h"
#include "control/math_util.h"

namespace skyprune::control {
namespace {

int checkedHorizon(const MpcConfig& c, double inertia_kgm2, double step_s, double u_min,
                   double u_max) {
  c.validate();
  using detail::require;
  require(inertia_kgm2 > 0.0 && std::isfinite(inertia_kgm2), "mpc.inertia_kgm2", inertia_kgm2,
          "> 0");
  require(step_s > 0.0 && std::isfinite(step_s), "mpc.step_s", step_s, "> 0");
  require(u_max > u_min, "mpc.u_max", u_max, "u_max > u_min");
  const double n = std::round(c.horizon_s / step_s);
  require(n <= 1000.0, "mpc.horizon_s", c.horizon_s, "at most 1000 control periods");
  return std::max(1, static_cast<int>(n));
}

// Stabilising solution of the DARE P = Q + A'PA - A'PB (R + B'PB)^-1 B'PA by fixed-point
// iteration from P = Q (converges monotonically for a stabilisable, detectable pair).
Eigen::Matrix2d solveDare(const Eigen::Matrix2d& A, const Eigen::Vector2d& B,
                          const Eigen::Matrix2d& Q, double R) {
  Eigen::Matrix2d P = Q;
  for (int it = 0; it < 1000000; ++it) {
    const Eigen::RowVector2d K = (B.transpose() * P * A) / (R + B.dot(P * B));
    Eigen::Matrix2d P_next = Q + A.transpose() * P * A - A.transpose() * P * B * K;
    P_next = 0.5 * (P_next + P_next.transpose());
    const double change = (P_next - P).cwiseAbs().maxCoeff();
    P = P_next;
    if (change <= 1e-13 * P.cwiseAbs().maxCoeff()) return P;
  }
  assert(false && "MPC terminal weight: Riccati iteration did not converge");
  return P;
}

}  // namespace

MpcAxis::Condensed MpcAxis::condense(const MpcConfig& c, double inertia_kgm2, double step_s,
                                     int horizon) {
  const double T = step_s;
  Eigen::Matrix2d A;
  A << 1.0, T, 0.0, 1.0;
  const Eigen::Vector2d B(T * T / (2.0 * inertia_kgm2), T / inertia_kgm2);
  const Eigen::Matrix2d Q = Eigen::Vector2d(c.q_angle, c.q_rate).asDiagonal();

  Condensed m;
  m.P = solveDare(A, B, Q, c.r);

  const Eigen::Index N = horizon;
  // Prediction X = Phi x0 + Gamma U with X = [x_1; ...; x_N].
  Eigen::MatrixXd Phi(2 * N, 2);
  Eigen::MatrixXd Gamma = Eigen::MatrixXd::Zero(2 * N, N);
  Eigen::Matrix2d Ak = Eigen::Matrix2d::Identity();
  std::vector<Eigen::Vector2d> AkB(static_cast<std::size_t>(N));  // A^k B, k = 0 .. N-1
  for (Eigen::Index k = 0; k < N; ++k) {
    AkB[static_cast<std::size_t>(k)] = Ak * B;
    Ak = A * Ak;
    Phi.block<2, 2>(2 * k, 0) = Ak;
  }
  for (Eigen::Index k = 0; k < N; ++k)
    for (Eigen::Index j = 0; j <= k; ++j)
      Gamma.block<2, 1>(2 * k, j) = AkB[static_cast<std::size_t>(k - j)];

  // Q_bar Gamma and Q_bar Phi without forming the 2N x 2N weight.
  Eigen::MatrixXd QG(2 * N, N), QPhi(2 * N, 2), QS(2 * N, 2);
  for (Eigen::Index k = 0; k < N; ++k) {
    const Eigen::Matrix2d& W = (k == N - 1) ? m.P : Q;
    QG.middleRows(2 * k, 2) = W * Gamma.middleRows(2 * k, 2);
    QPhi.middleRows(2 * k, 2) = W * Phi.middleRows(2 * k, 2);
    QS.middleRows(2 * k, 2) = W;
  }
  m.H = Gamma.transpose() * QG;
  m.H.diagonal().array() += c.r;
  m.H = 0.5 * (m.H + m.H.transpose());
  m.F = Gamma.transpose() * QPhi;
  m.Gr = Gamma.transpose() * QS;
  return m;
}

MpcAxis::MpcAxis(const MpcConfig& c, double inertia_kgm2, double step_s, double u_min,
                 double u_max)
    : MpcAxis(c, checkedHorizon(c, inertia_kgm2, step_s, u_min, u_max), inertia_kgm2, step_s,
              u_min, u_max) {}

MpcAxis::MpcAxis(const MpcConfig& c, int horizon, double inertia_kgm2, double step_s,
                 double u_min, double u_max)
    : MpcAxis(c, horizon, u_min, u_max, condense(c, inertia_kgm2, step_s, horizon)) {}

MpcAxis::MpcAxis(const MpcConfig& c, int horizon, double u_min, double u_max, Condensed&& m)
    : config_(c),
      horizon_(horizon),
      u_min_(u_min),
      u_max_(u_max),
      P_(m.P),
      F_(std::move(m.F)),
      Gr_(std::move(m.Gr)),
      solver_(m.H),
      lo_(Eigen::VectorXd::Constant(horizon, u_min)),
      hi_(Eigen::VectorXd::Constant(horizon, u_max)),
      u_prev_(Eigen::VectorXd::Zero(horizon)) {}

MpcAxis::Output MpcAxis::update(const Input& in) {
  // The angle enters the prediction only through theta - theta_ref (A^k maps [1, 0] to itself),
  // so shift both by theta_ref; wrapping the difference keeps a yaw near +-pi from commanding a
  // full turn.
  const Eigen::Vector2d x0(wrapAngle(in.angle_rad - in.angle_ref_rad), in.rate_radps);
  const Eigen::Vector2d r(0.0, in.rate_ref_radps);
  const Eigen::VectorXd g = F_ * x0 - Gr_ * r;

  // Warm start: the previous plan shifted by one period, its last move repeated.
  const Eigen::Index N = horizon_;
  Eigen::VectorXd warm(N);
  if (N > 1) warm.head(N - 1) = u_prev_.tail(N - 1);
  warm(N - 1) = u_prev_(N - 1);

  const BoxQpResult qp = solver_.solve(g, lo_, hi_, warm);
  u_prev_ = qp.x;
  return {qp.x(0), qp.iterations, qp.converged};
}

}  // namespace skyprune::control
