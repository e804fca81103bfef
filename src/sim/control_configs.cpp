#include "sim/control_configs.h"

namespace skyprune::sim {

control::EsoConfig toEsoConfig(const EsoSection& s, int axis) {
  control::EsoConfig c;
  c.type = s.type == "linear" ? control::EsoConfig::Type::Linear : control::EsoConfig::Type::Nonlinear;
  c.bandwidth_radps = s.bandwidth_radps[axis];
  c.alpha1 = s.alpha1;
  c.alpha2 = s.alpha2;
  c.delta = s.delta;
  return c;
}

control::NftsmConfig toNftsmConfig(const NftsmSection& s, int axis) {
  control::NftsmConfig c;
  c.k1 = s.k1[axis];
  c.g1 = s.g1[axis];
  c.k2 = s.k2[axis];
  c.g2 = s.g2[axis];
  c.epsilon = s.epsilon[axis];
  c.k = s.k[axis];
  c.phi = s.phi[axis];
  return c;
}

control::MpcConfig toMpcConfig(const MpcSection& s) {
  control::MpcConfig c;
  c.horizon_s = s.horizon_s;
  c.q_angle = s.q_angle;
  c.q_rate = s.q_rate;
  c.r = s.r;
  return c;
}

control::Px4PidConfig toPx4Config(const PidSection& s) {
  control::Px4PidConfig c;
  c.attitude_p = s.attitude_p;
  c.yaw_weight = s.yaw_weight;
  c.rate_p = s.rate_p;
  c.rate_i = s.rate_i;
  c.rate_d = s.rate_d;
  c.integrator_limit = s.integrator_limit;
  c.rate_max_radps = s.rate_max_radps;
  return c;
}

}  // namespace skyprune::sim
