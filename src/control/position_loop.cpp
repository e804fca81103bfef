#include "control/position_loop.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <string>

#include "common/config_check.h"

namespace skyprune::control {
namespace {

void requireNonNegative(const Eigen::Vector3d& v, const std::string& key) {
  for (int i = 0; i < 3; ++i)
    detail::require(v(i) >= 0.0 && std::isfinite(v(i)), key + "[" + std::to_string(i) + "]", v(i),
                    ">= 0");
}

// Floor on cos(roll) cos(pitch) in the tilt compensation of the thrust: beyond ~60 deg of
// combined tilt the compensation would ask for more thrust than it can give usefully.
constexpr double kMinTiltCosine = 0.5;

// Limit the norm of the horizontal part of v to limit (z untouched).
void limitHorizontal(Eigen::Vector3d& v, double limit) {
  const double n = v.head<2>().norm();
  if (n > limit) v.head<2>() *= limit / n;
}

}  // namespace

void PositionLoopConfig::validate() const {
  using detail::require;
  require(mass_kg > 0.0 && std::isfinite(mass_kg), "position_loop.mass_kg", mass_kg, "> 0");
  require(gravity_mps2 > 0.0 && std::isfinite(gravity_mps2), "position_loop.gravity_mps2",
          gravity_mps2, "> 0");
  requireNonNegative(pos_p, "position_loop.pos_p");
  requireNonNegative(vel_p, "position_loop.vel_p");
  requireNonNegative(vel_i, "position_loop.vel_i");
  require(max_speed_xy_mps > 0.0, "position_loop.max_speed_xy_mps", max_speed_xy_mps, "> 0");
  require(max_speed_z_mps > 0.0, "position_loop.max_speed_z_mps", max_speed_z_mps, "> 0");
  require(max_tilt_rad > 0.0 && max_tilt_rad < 0.5 * std::numbers::pi,
          "position_loop.max_tilt_rad", max_tilt_rad, "0 < max_tilt_rad < pi/2");
  require(max_accel_z_mps2 > 0.0 && max_accel_z_mps2 <= gravity_mps2,
          "position_loop.max_accel_z_mps2", max_accel_z_mps2, "0 < max_accel_z_mps2 <= gravity_mps2");
}

PositionLoop::PositionLoop(const PositionLoopConfig& c) : config_(c) { config_.validate(); }

void PositionLoop::reset() { vel_int_.setZero(); }

PositionLoop::Output PositionLoop::update(const Input& in, double dt_s) {
  assert(dt_s > 0.0);
  const PositionLoopConfig& c = config_;
  const double g = c.gravity_mps2;

  // Position P -> velocity setpoint (feed-forward plus correction), limited.
  Eigen::Vector3d v_sp = in.v_ref_W_mps + c.pos_p.cwiseProduct(in.p_ref_W_m - in.p_W_m);
  limitHorizontal(v_sp, c.max_speed_xy_mps);
  v_sp.z() = std::clamp(v_sp.z(), -c.max_speed_z_mps, c.max_speed_z_mps);

  // Velocity PI -> acceleration.
  const Eigen::Vector3d e_v = v_sp - in.v_W_mps;
  Eigen::Vector3d a_raw = in.a_ref_W_mps2 + c.vel_p.cwiseProduct(e_v) + vel_int_;

  // Vertical first: it sets the thrust that bounds the horizontal acceleration through the tilt.
  const double a_z = std::clamp(a_raw.z(), -c.max_accel_z_mps2, c.max_accel_z_mps2);
  const double a_xy_max = (g + a_z) * std::tan(c.max_tilt_rad);
  Eigen::Vector3d a_cmd(a_raw.x(), a_raw.y(), a_z);
  if (!in.hold_xy) a_cmd.head<2>().setZero();
  limitHorizontal(a_cmd, a_xy_max);

  // Integrator with anti-windup: integrate an axis only if its output is not limited, or if the
  // error would pull it back out of the limit; keep it within the limit it could ever use.
  const bool z_limited = a_z != a_raw.z();
  if (!z_limited || e_v.z() * a_raw.z() < 0.0)
    vel_int_.z() = std::clamp(vel_int_.z() + c.vel_i.z() * e_v.z() * dt_s, -c.max_accel_z_mps2,
                              c.max_accel_z_mps2);
  if (in.hold_xy) {
    const bool xy_limited = a_raw.head<2>().norm() > a_xy_max;
    if (!xy_limited || e_v.head<2>().dot(a_raw.head<2>()) < 0.0) {
      vel_int_.head<2>() += c.vel_i.head<2>().cwiseProduct(e_v.head<2>()) * dt_s;
      limitHorizontal(vel_int_, g * std::tan(c.max_tilt_rad));
    }
  }

  Output out;
  out.yaw_ref_rad = in.yaw_ref_rad;
  out.accel_cmd_W_mps2 = a_cmd;
  out.roll_ref_rad = 0.0;
  out.pitch_ref_rad = 0.0;
  if (in.hold_xy) {
    // Desired thrust direction in the yaw-aligned frame: [forward, left, up] specific force.
    const double cy = std::cos(in.yaw_ref_rad), sy = std::sin(in.yaw_ref_rad);
    const double a_fwd = cy * a_cmd.x() + sy * a_cmd.y();
    const double a_left = -sy * a_cmd.x() + cy * a_cmd.y();
    const double up = g + a_z;  // > 0 since max_accel_z <= g
    // cos(phi) sin(theta) : -sin(phi) : cos(phi) cos(theta) = a_fwd : a_left : up.
    out.pitch_ref_rad = std::clamp(std::atan2(a_fwd, up), -c.max_tilt_rad, c.max_tilt_rad);
    out.roll_ref_rad = std::clamp(std::atan2(-a_left, std::hypot(a_fwd, up)), -c.max_tilt_rad,
                                  c.max_tilt_rad);
  }

  const double tilt_cos = std::max(kMinTiltCosine, std::cos(in.roll_rad) * std::cos(in.pitch_rad));
  out.collective_N = std::max(0.0, c.mass_kg * (g + a_z) / tilt_cos);
  return out;
}

}  // namespace skyprune::control
