#include "control/px4_pid.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <string>

#include "common/config_check.h"

namespace skyprune::control {
namespace {

void requireVector(const Eigen::Vector3d& v, const std::string& key, bool strictly_positive) {
  for (int i = 0; i < 3; ++i) {
    const double x = v(i);
    const bool ok = std::isfinite(x) && (strictly_positive ? x > 0.0 : x >= 0.0);
    detail::require(ok, key + "[" + std::to_string(i) + "]", x, strictly_positive ? "> 0" : ">= 0");
  }
}

// Unallocated torque below this is round-off of the allocator, not saturation (N m).
constexpr double kSaturationThreshold_Nm = 1e-9;

// PX4's I-term attenuation scale: 400 deg/s.
constexpr double kIFactorRate_radps = 400.0 * std::numbers::pi / 180.0;

}  // namespace

Px4AttitudeP::Px4AttitudeP(const Px4PidConfig& c)
    : gain_(c.attitude_p), yaw_weight_(c.yaw_weight), rate_max_radps_(c.rate_max_radps) {
  c.validate();
  gain_(2) /= yaw_weight_;
}

Eigen::Vector3d Px4AttitudeP::update(const Eigen::Quaterniond& q_WB,
                                     const Eigen::Quaterniond& q_WB_ref) const {
  const Eigen::Quaterniond q = q_WB.normalized();
  const Eigen::Quaterniond qd = q_WB_ref.normalized();

  // Reduced attitude: the shortest rotation (in W) of the current thrust axis onto the desired.
  const Eigen::Vector3d e_z = q * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d e_z_d = qd * Eigen::Vector3d::UnitZ();
  Eigen::Quaterniond qd_red = Eigen::Quaterniond::FromTwoVectors(e_z, e_z_d);
  if (std::abs(qd_red.x()) > 1.0 - 1e-5 || std::abs(qd_red.y()) > 1.0 - 1e-5) {
    // Thrust axes opposite: the full attitude error already has no yaw part worth separating.
    qd_red = qd;
  } else {
    qd_red = qd_red * q;
  }

  // The rotation left between the reduced and the full setpoint is about the body z axis.
  Eigen::Quaterniond q_mix = qd_red.inverse() * qd;
  if (q_mix.w() < 0.0) q_mix.coeffs() = -q_mix.coeffs();
  const double w_mix = std::clamp(q_mix.w(), -1.0, 1.0);
  const double z_mix = std::clamp(q_mix.z(), -1.0, 1.0);
  const Eigen::Quaterniond q_yaw(std::cos(yaw_weight_ * std::acos(w_mix)), 0.0, 0.0,
                                 std::sin(yaw_weight_ * std::asin(z_mix)));
  const Eigen::Quaterniond q_cmd = qd_red * q_yaw;

  // Error rotation from the current to the commanded attitude, in body axes.
  Eigen::Quaterniond q_e = q.inverse() * q_cmd;
  if (q_e.w() < 0.0) q_e.coeffs() = -q_e.coeffs();
  const Eigen::Vector3d e = 2.0 * q_e.vec();

  Eigen::Vector3d rate_sp = gain_.cwiseProduct(e);
  return rate_sp.cwiseMax(-rate_max_radps_).cwiseMin(rate_max_radps_);
}

Px4RatePid::Px4RatePid(const Px4PidConfig& c, const Eigen::Vector3d& torque_authority_Nm)
    : config_(c), authority_Nm_(torque_authority_Nm) {
  config_.validate();
  requireVector(torque_authority_Nm, "px4_pid.torque_authority_Nm", true);
}

void Px4RatePid::reset() {
  integral_.setZero();
  rate_prev_.setZero();
  rate_dot_f_.setZero();
  have_prev_ = false;
}

Eigen::Vector3d Px4RatePid::update(const Input& in, double dt_s) {
  assert(dt_s > 0.0);
  // Low-pass filtered derivative of the measured rate (exact first-order discretisation).
  if (have_prev_) {
    const Eigen::Vector3d raw = (in.rate_radps - rate_prev_) / dt_s;
    const double a = 1.0 - std::exp(-2.0 * std::numbers::pi * config_.d_cutoff_hz * dt_s);
    rate_dot_f_ += a * (raw - rate_dot_f_);
  }
  rate_prev_ = in.rate_radps;
  have_prev_ = true;

  Eigen::Vector3d error = in.rate_sp_radps - in.rate_radps;
  // Output from the integrator state at the start of the tick (PX4 order).
  const Eigen::Vector3d torque_n = config_.rate_p.cwiseProduct(error) + integral_ -
                                   config_.rate_d.cwiseProduct(rate_dot_f_) +
                                   config_.rate_ff.cwiseProduct(in.rate_sp_radps);

  for (int i = 0; i < 3; ++i) {
    if (in.unallocated_torque_Nm(i) > kSaturationThreshold_Nm) error(i) = std::min(error(i), 0.0);
    if (in.unallocated_torque_Nm(i) < -kSaturationThreshold_Nm) error(i) = std::max(error(i), 0.0);
    const double r = error(i) / kIFactorRate_radps;
    const double i_factor = std::max(0.0, 1.0 - r * r);
    const double next = integral_(i) + i_factor * config_.rate_i(i) * error(i) * dt_s;
    if (std::isfinite(next))
      integral_(i) = std::clamp(next, -config_.integrator_limit(i), config_.integrator_limit(i));
  }
  return torque_n.cwiseProduct(authority_Nm_);
}

}  // namespace skyprune::control
