// Linear MPC baseline (docs/model.md §6): horizon, terminal weight, the condensed solution written out
// independently, closed-loop step response.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "control/mpc.h"

namespace skyprune::control {
namespace {

constexpr double kInertia_kgm2 = 0.8;
constexpr double kStep_s = 0.004;

TEST(Mpc, HorizonFromTime) {
  const MpcConfig c;
  EXPECT_EQ(MpcAxis(c, kInertia_kgm2, kStep_s, -10.0, 10.0).horizonSteps(), 30);
  MpcConfig tiny;
  tiny.horizon_s = 0.001;
  EXPECT_EQ(MpcAxis(tiny, kInertia_kgm2, kStep_s, -10.0, 10.0).horizonSteps(), 1);
  EXPECT_THROW(MpcAxis(c, kInertia_kgm2, kStep_s, 1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(MpcAxis(c, 0.0, kStep_s, -1.0, 1.0), std::invalid_argument);
  MpcConfig bad;
  bad.r = -1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Mpc, TerminalWeightSolvesRiccati) {
  constexpr double kRelTol = 1e-9;
  const MpcConfig c;
  const MpcAxis mpc(c, kInertia_kgm2, kStep_s, -10.0, 10.0);
  Eigen::Matrix2d A;
  A << 1.0, kStep_s, 0.0, 1.0;
  const Eigen::Vector2d B(kStep_s * kStep_s / (2.0 * kInertia_kgm2), kStep_s / kInertia_kgm2);
  const Eigen::Matrix2d Q = Eigen::Vector2d(c.q_angle, c.q_rate).asDiagonal();
  const Eigen::Matrix2d& P = mpc.terminalWeight();
  const Eigen::Matrix2d residual = Q + A.transpose() * P * A -
                                   A.transpose() * P * B * (B.transpose() * P * A) /
                                       (c.r + B.dot(P * B)) -
                                   P;
  EXPECT_LE(residual.cwiseAbs().maxCoeff(), kRelTol * P.cwiseAbs().maxCoeff());
  EXPECT_GT(P.determinant(), 0.0);
}

TEST(Mpc, UnconstrainedFirstMoveEqualsCondensedClosedForm) {
  // Build the prediction by simulating unit inputs (independent of the production code).
  constexpr double kRelTol = 1e-9;
  const MpcConfig c;
  MpcAxis mpc(c, kInertia_kgm2, kStep_s, -1e6, 1e6);
  const int N = mpc.horizonSteps();
  Eigen::Matrix2d A;
  A << 1.0, kStep_s, 0.0, 1.0;
  const Eigen::Vector2d B(kStep_s * kStep_s / (2.0 * kInertia_kgm2), kStep_s / kInertia_kgm2);
  Eigen::MatrixXd Phi(2 * N, 2), Gamma = Eigen::MatrixXd::Zero(2 * N, N);
  Eigen::MatrixXd Qbar = Eigen::MatrixXd::Zero(2 * N, 2 * N);
  for (int k = 0; k < N; ++k) {
    Eigen::Matrix2d Ak = Eigen::Matrix2d::Identity();
    for (int i = 0; i <= k; ++i) Ak = A * Ak;
    Phi.block(2 * k, 0, 2, 2) = Ak;
    Qbar.block(2 * k, 2 * k, 2, 2) =
        k == N - 1 ? mpc.terminalWeight() : Eigen::Matrix2d(Eigen::Vector2d(c.q_angle, c.q_rate).asDiagonal());
  }
  for (int j = 0; j < N; ++j) {
    Eigen::Vector2d x = B;  // response to a unit move at step j
    for (int k = j; k < N; ++k) {
      Gamma.block(2 * k, j, 2, 1) = x;
      x = A * x;
    }
  }
  const MpcAxis::Input in{0.05, -0.4, 0.2, 0.1};
  const Eigen::Vector2d x0(in.angle_rad, in.rate_radps);
  Eigen::VectorXd rbar(2 * N);
  for (int k = 0; k < N; ++k) rbar.segment(2 * k, 2) = Eigen::Vector2d(in.angle_ref_rad, in.rate_ref_radps);
  const Eigen::MatrixXd H =
      Gamma.transpose() * Qbar * Gamma + c.r * Eigen::MatrixXd::Identity(N, N);
  const Eigen::VectorXd U = H.ldlt().solve(-Gamma.transpose() * Qbar * (Phi * x0 - rbar));
  const MpcAxis::Output out = mpc.update(in);
  EXPECT_TRUE(out.converged);
  EXPECT_NEAR(out.u, U(0), kRelTol * std::abs(U(0)));
}

struct Plant {
  double theta = 0.0, rate = 0.0;
  void step(double u, double dt) {
    const double acc = u / kInertia_kgm2;
    theta += rate * dt + 0.5 * acc * dt * dt;
    rate += acc * dt;
  }
};

TEST(Mpc, ClosedLoopStepWithoutOvershoot) {
  constexpr double kStepRef_rad = 0.2;
  constexpr double kMaxOvershoot = 0.02;  // fraction of the step
  constexpr double kSettleTol_rad = 1e-3;
  constexpr double kSettleBy_s = 0.8;  // at 5 N m the bang-bang minimum time alone is 0.36 s
  for (double u_max : {1e6, 10.0, 5.0}) {  // unconstrained, then saturating
    SCOPED_TRACE(testing::Message() << "u_max = " << u_max << " N m");
    // The model's reference weights (docs/model.md section 6): the robot's default q_rate is ten
    // times higher, to damp the motor lag the MPC's model leaves out.
    MpcConfig c;
    c.q_rate = 10.0;
    MpcAxis mpc(c, kInertia_kgm2, kStep_s, -u_max, u_max);
    Plant p;
    double peak = 0.0;
    int worst_iterations = 0;
    bool all_converged = true;
    for (int k = 0; k < static_cast<int>(kSettleBy_s / kStep_s); ++k) {
      const MpcAxis::Output out = mpc.update({p.theta, p.rate, kStepRef_rad, 0.0});
      EXPECT_LE(std::abs(out.u), u_max * (1.0 + 1e-12));
      worst_iterations = std::max(worst_iterations, out.qp_iterations);
      all_converged = all_converged && out.converged;
      p.step(out.u, kStep_s);
      peak = std::max(peak, p.theta);
    }
    RecordProperty("worst_qp_iterations", worst_iterations);
    RecordProperty("peak_rad", std::to_string(peak));
    EXPECT_TRUE(all_converged);
    EXPECT_LE(peak, kStepRef_rad * (1.0 + kMaxOvershoot));
    EXPECT_NEAR(p.theta, kStepRef_rad, kSettleTol_rad);
    EXPECT_NEAR(p.rate, 0.0, 10.0 * kSettleTol_rad);
  }
}

}  // namespace
}  // namespace skyprune::control
