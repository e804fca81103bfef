#include "control/nftsm.h"

#include <cassert>
#include <cmath>

#include "common/config_check.h"
#include "control/math_util.h"

namespace skyprune::control {

void NftsmConfig::validate() const {
  using detail::require;
  require(k1 > 0.0 && std::isfinite(k1), "nftsm.k1", k1, "> 0");
  require(g2 > 1.0 && g2 < 2.0, "nftsm.g2", g2, "1 < g2 < 2");
  require(g1 > g2 && std::isfinite(g1), "nftsm.g1", g1, "g1 > g2");
  require(k2 > 0.0 && std::isfinite(k2), "nftsm.k2", k2, "> 0");
  require(epsilon > 0.0 && std::isfinite(epsilon), "nftsm.epsilon", epsilon, "> 0");
  require(k > 0.0 && std::isfinite(k), "nftsm.k", k, "> 0");
  require(phi > 0.0 && std::isfinite(phi), "nftsm.phi", phi, "> 0");
}

NftsmAxis::NftsmAxis(const NftsmConfig& c) : config_(c) { config_.validate(); }

NftsmAxis::Output NftsmAxis::update(const Input& in) const {
  assert(in.b0 > 0.0);
  const NftsmConfig& c = config_;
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

double nftsmSlidingTimeBound_s(const NftsmConfig& c, double e1_0_rad) {
  return c.g2 / (c.g2 - 1.0) * std::pow(c.k2, 1.0 / c.g2) *
         std::pow(std::abs(e1_0_rad), 1.0 - 1.0 / c.g2);
}

}  // namespace skyprune::control
