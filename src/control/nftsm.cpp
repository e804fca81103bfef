#include "control/nftsm.h"

#include <cassert>
#include <cmath>

#include "common/config_check.h"

#include <string>
#include "control/math_util.h"

namespace skyprune::control {

void NftsmConfig::validate() const {
  checkFields(*this, "nftsm");
  for (int i = 0; i < 3; ++i) {
    detail::require(g1[i] > g2[i], "nftsm.g1[" + std::to_string(i) + "]", g1[i], "g1 > g2 (" + formatValue(g2[i]) + ")");
  }
}

namespace {
NftsmAxis::Gains axisGains(const NftsmConfig& c, int i) {
  c.validate();
  detail::require(i >= 0 && i < 3, "nftsm.axis", i, "0, 1 or 2");
  return {c.k1[i], c.g1[i], c.k2[i], c.g2[i], c.epsilon[i], c.k[i], c.phi[i]};
}
}  // namespace

NftsmAxis::NftsmAxis(const NftsmConfig& c, int axis) : gains_(axisGains(c, axis)) {}

NftsmAxis::Output NftsmAxis::update(const Input& in) const {
  assert(in.b0 > 0.0);
  const Gains& c = gains_;
  const double e1 = wrapAngle(in.angle_rad - in.angle_ref_rad);
  const double e2 = in.rate_radps - in.rate_ref_radps;
  const double s = e1 + c.k1 * sig(e1, c.g1) + c.k2 * sig(e2, c.g2);

  // Equivalent control: cancels the drift of s along the trajectory. With g1 > g2 > 1 both
  // exponents g1 - 1 and 2 - g2 are positive, so the term is bounded near e = 0.
  const double equivalent = (1.0 + c.k1 * c.g1 * powNonNegative(std::abs(e1), c.g1 - 1.0)) *
                            sig(e2, 2.0 - c.g2) / (c.k2 * c.g2);
  const double reaching = c.epsilon * sat(s / c.phi) + c.k * s;
  const double u =
      (in.accel_ref_radps2 - in.disturbance_radps2 - equivalent - reaching) / in.b0;
  return {u, s, e1, e2};
}

double nftsmSlidingTimeBound_s(const NftsmConfig& c, int axis, double e1_0_rad) {
  const double g2 = c.g2[axis], k2 = c.k2[axis];
  return g2 / (g2 - 1.0) * std::pow(k2, 1.0 / g2) * std::pow(std::abs(e1_0_rad), 1.0 - 1.0 / g2);
}

}  // namespace skyprune::control
