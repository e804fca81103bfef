#include "cutting/saw_motor.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "common/config_check.h"

namespace skyprune::cutting {

double SawMotorConfig::torqueConstant_NmpA() const {
  return 60.0 / (2.0 * std::numbers::pi * kv_rpm_per_V);
}

double SawMotorConfig::noLoadSpeed_radps() const { return supply_V / torqueConstant_NmpA(); }

SawMotor::SawMotor(const SawMotorConfig& config) : config_(config) {
  config_.validate();
  k_ = config_.torqueConstant_NmpA();
}

void SawMotor::reset(double speed_radps) {
  assert(speed_radps >= 0.0);
  omega_ = speed_radps;
}

double SawMotor::kineticEnergy_J() const { return 0.5 * config_.inertia_kgm2 * omega_ * omega_; }

double SawMotor::driveTorque_Nm(double speed_radps) const {
  const double i = (config_.supply_V - k_ * speed_radps) / config_.resistance_ohm;
  return k_ * std::clamp(i, -config_.current_limit_A, config_.current_limit_A);
}

SawMotor::Output SawMotor::update(const Input& in, double dt_s) {
  assert(dt_s > 0.0);
  assert(in.load_Nm >= 0.0 && in.brake_Nm >= 0.0);
  const SawMotorConfig& c = config_;
  const double resist = c.coulomb_Nm + std::max(in.load_Nm, 0.0) + std::max(in.brake_Nm, 0.0);
  const double m = c.inertia_kgm2 / dt_s;  // J / dt

  auto drive = [&](double w) { return in.enabled ? driveTorque_Nm(w) : 0.0; };

  if (omega_ <= 0.0 && drive(0.0) <= resist) {
    omega_ = 0.0;  // static: the resisting torques hold the blade
  } else {
    // Backward Euler: g(w) = m (w - omega) - drive(w) + c w + resist = 0. g is strictly increasing
    // (drive is non-increasing), so the root lies in exactly one linear piece of drive.
    // On a piece drive(w) = a0 - a1 w, the root is w = (m omega + a0 - resist) / (m + a1 + c).
    auto solve = [&](double a0, double a1) {
      return (m * omega_ + a0 - resist) / (m + a1 + c.viscous_Nmspr);
    };
    double w = 0.0;
    if (!in.enabled) {
      w = solve(0.0, 0.0);
    } else {
      const double r = c.resistance_ohm;
      const double w_lo = (c.supply_V - r * c.current_limit_A) / k_;  // below: i = +I_max
      const double w_hi = (c.supply_V + r * c.current_limit_A) / k_;  // above: i = -I_max
      auto g = [&](double x) { return m * (x - omega_) - drive(x) + c.viscous_Nmspr * x + resist; };
      if (g(w_lo) >= 0.0) {
        w = solve(k_ * c.current_limit_A, 0.0);
      } else if (g(w_hi) <= 0.0) {
        w = solve(-k_ * c.current_limit_A, 0.0);
      } else {
        w = solve(k_ * c.supply_V / r, k_ * k_ / r);
      }
    }
    // A root below zero means the resisting torques stop the blade within the step: they cannot
    // reverse it, so it comes to rest.
    omega_ = std::max(w, 0.0);
  }

  Output out{};
  out.speed_radps = omega_;
  out.motor_torque_Nm = drive(omega_);
  out.current_A = out.motor_torque_Nm / k_;
  out.reaction_on_mount_Nm = -out.motor_torque_Nm;
  out.stalled = in.enabled && omega_ < c.stall_fraction * c.noLoadSpeed_radps();
  return out;
}

}  // namespace skyprune::cutting
