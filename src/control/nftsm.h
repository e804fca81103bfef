// Nonsingular fast terminal sliding mode (NFTSM) attitude law for one axis, with ESO
// compensation of the lumped disturbance (docs/model.md §5).
//
// Surface after L. Yang and J. Yang, "Nonsingular fast terminal sliding-mode control for
// nonlinear dynamical systems", Int. J. Robust Nonlinear Control 21(16), 2011:
//   s = e1 + k1 sig^g1(e1) + k2 sig^g2(e2),   e1 = theta - theta_d (rad), e2 = theta_dot - theta_dot_d
// with 1 < g2 < 2 and g1 > g2, and the exponential reaching law s_dot = -eps sign(s) - k s
// (sign replaced by sat(s / phi) against chattering). Every exponent in the control is >= 0: the
// singular |e2|^(1 - g2) term of the plain terminal sliding mode never appears.
#pragma once

#include "common/config_fields.h"

#include <Eigen/Core>

namespace skyprune::control {

/// NFTSM gains per axis [roll, pitch, yaw]: scenario keys `controller.nftsm.*`. Yaw has a tenth of
/// the torque authority of roll and pitch per unit inertia, so its terminal term is slower (larger k2).
struct NftsmConfig {
  Eigen::Vector3d k1{1.0, 1.0, 1.0};        ///< weight of the fast term sig^g1(e1), > 0 (1/rad^(g1-1))
  Eigen::Vector3d g1{2.0, 2.0, 2.0};        ///< fast exponent, g1 > g2
  Eigen::Vector3d k2{0.15, 0.15, 0.5};      ///< weight of the terminal term sig^g2(e2), > 0
  Eigen::Vector3d g2{5.0 / 3.0, 5.0 / 3.0, 5.0 / 3.0};  ///< terminal exponent, 1 < g2 < 2
  Eigen::Vector3d epsilon{10.0, 10.0, 10.0};  ///< constant reaching rate, > 0 (rad/s^2)
  Eigen::Vector3d k{50.0, 50.0, 50.0};        ///< proportional reaching rate, > 0 (1/s^2 scale)
  Eigen::Vector3d phi{0.02, 0.02, 0.02};      ///< boundary-layer width of sat(s / phi), > 0
  template <class V> void fields(V& v) {
    v.field("k1", k1, Range::positive());
    v.field("g1", g1, Range::positive());
    v.field("k2", k2, Range::positive());
    v.field("g2", g2, Range{1.0, 2.0, true, true});
    v.field("epsilon", epsilon, Range::positive());
    v.field("k", k, Range::positive());
    v.field("phi", phi, Range::positive());
  }
  /// The ranges of fields() and g1 > g2 per axis; throws std::invalid_argument naming the key.
  void validate() const;
};

class NftsmAxis {
 public:
  struct Input {
    double angle_rad;           // measured or estimated angle theta
    double rate_radps;          // measured or estimated rate (the ESO's z2 is a good choice)
    double angle_ref_rad;       // theta_d
    double rate_ref_radps;      // theta_dot_d
    double accel_ref_radps2;    // theta_dd_d
    double disturbance_radps2;  // ESO z3 (0 without an observer)
    double b0;                  // 1/J of the axis, 1/(kg m^2), > 0
  };
  struct Output {
    double u;         // virtual control; a torque in N m since b0 = 1/J
    double s;         // sliding variable
    double e1_rad;    // theta - theta_d, wrapped to (-pi, pi]
    double e2_radps;  // theta_dot - theta_dot_d
  };

  // The law of one axis (0 roll, 1 pitch, 2 yaw); throws std::invalid_argument on a bad config.
  NftsmAxis(const NftsmConfig& c, int axis);

  // The docs/model.md §5 law:
  //   u = (1/b0) [ theta_dd_d - z3 - (1/(k2 g2)) (1 + k1 g1 |e1|^(g1-1)) |e2|^(2-g2) sign(e2)
  //               - eps sat(s/phi) - k s ]
  // which makes s_dot = k2 g2 |e2|^(g2-1) (-eps sat(s/phi) - k s) on the nominal plant.
  Output update(const Input& in) const;

  /// This axis' gains.
  struct Gains {
    double k1, g1, k2, g2, epsilon, k, phi;
  };
  const Gains& gains() const { return gains_; }

 private:
  Gains gains_;
};

// Upper bound on the time for e1 to reach 0 once on s = 0 (docs/model.md §5):
//   t_s <= g2/(g2-1) * k2^(1/g2) * |e1(0)|^(1 - 1/g2)
// obtained by dropping the k1 term, which only speeds the motion up. Seconds.
double nftsmSlidingTimeBound_s(const NftsmConfig& c, int axis, double e1_0_rad);

}  // namespace skyprune::control
