#include "control/eso.h"

#include <cassert>
#include <cmath>

#include "common/config_check.h"
#include "control/math_util.h"

namespace skyprune::control {

EsoGains esoGains(const EsoConfig& config, int axis) {
  const double w = config.bandwidth_radps[axis];
  if (config.type == EsoConfig::Type::Linear) return {3.0 * w, 3.0 * w * w, w * w * w};
  return {3.0 * w, 3.0 * w * w * std::pow(config.delta, 1.0 - config.alpha1),
          w * w * w * std::pow(config.delta, 1.0 - config.alpha2)};
}

Eso::Eso(const EsoConfig& config, int axis, double b0)
    : type_(config.type),
      alpha1_(config.alpha1),
      alpha2_(config.alpha2),
      delta_(config.delta),
      gains_(esoGains(config, axis)),
      b0_(b0),
      inner_slope1_(std::pow(config.delta, config.alpha1 - 1.0)),
      inner_slope2_(std::pow(config.delta, config.alpha2 - 1.0)) {
  config.validate();
  detail::require(axis >= 0 && axis < 3, "eso.axis", axis, "0, 1 or 2");
  detail::require(b0 > 0.0 && std::isfinite(b0), "eso.b0", b0, "> 0 (1/J of the axis)");
}

void Eso::reset(double angle_rad, double rate_radps, double disturbance_radps2) {
  z_ = {wrapAngle(angle_rad), rate_radps, disturbance_radps2};
}

void Eso::setB0(double b0) {
  assert(b0 > 0.0);
  b0_ = b0;
}

Eso::Output Eso::update(const Input& in, double dt_s) {
  assert(dt_s > 0.0);
  const double e = wrapAngle(z_.angle_rad - in.angle_rad);
  double fe1 = e;
  double fe2 = e;
  if (type_ == EsoType::Nonlinear) {
    fe1 = fal(e, alpha1_, delta_, inner_slope1_);
    fe2 = fal(e, alpha2_, delta_, inner_slope2_);
  }
  // Explicit Euler: every right-hand side uses the state at the start of the step.
  const double z1_dot = z_.rate_radps - gains_.beta1 * e;
  const double z2_dot = z_.disturbance_radps2 - gains_.beta2 * fe1 + b0_ * in.u_prev;
  const double z3_dot = -gains_.beta3 * fe2;
  z_.angle_rad = wrapAngle(z_.angle_rad + dt_s * z1_dot);
  z_.rate_radps += dt_s * z2_dot;
  z_.disturbance_radps2 += dt_s * z3_dot;
  return z_;
}

}  // namespace skyprune::control
