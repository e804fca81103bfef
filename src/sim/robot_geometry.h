// The robot file's rotor and duct numbers as the allocator's geometry (control/allocation.h): one
// conversion, for the loop and for the benchmarks.
#pragma once

#include "control/allocation.h"
#include "sim/config.h"

#include <Eigen/Core>

#include <algorithm>

namespace skyprune::sim {

inline control::RotorGeometry rotorGeometry(const RobotConfig& r) {
  control::RotorGeometry g;
  g.arm_length_m = r.rotors.arm_length_m;
  g.k_f = r.rotors.k_f;
  g.k_m = r.rotors.k_m;
  g.omega_min_radps = r.rotors.omega_min_radps;
  g.omega_max_radps = r.rotors.omega_max_radps;
  return g;
}

inline control::DuctGeometry ductGeometry(const RobotConfig& r) {
  control::DuctGeometry d;
  d.half_spacing_m = r.ducts.half_spacing_m;
  d.max_thrust_N = r.ducts.max_thrust_N;
  return d;
}

/// Torque each axis can get at hover (nominal mass) without touching the rotor limits, N m: roll
/// and pitch move all four rotors by +-dF (4 a dF), yaw by the rotor yaw authority. The attitude
/// law's torque limit about the hover point (control::ControllerContext::torque_limit_Nm).
inline Eigen::Vector3d hoverTorqueAuthority_Nm(const RobotConfig& r, double gravity_mps2) {
  const control::RotorGeometry g = rotorGeometry(r);
  const double f_hover_N = r.mass_kg * gravity_mps2;
  const double F_bar = f_hover_N / 4.0;
  const double F_max = g.k_f * g.omega_max_radps * g.omega_max_radps;
  const double F_min = g.k_f * g.omega_min_radps * g.omega_min_radps;
  const double dF = std::min(F_max - F_bar, F_bar - F_min);
  const double a = g.halfSpan_m();
  return {4.0 * a * dF, 4.0 * a * dF, control::rotorYawAuthority_Nm(g, f_hover_N)};
}

}  // namespace skyprune::sim
