// What the robot file's numbers give the attitude laws: the torque each axis has at hover.
#pragma once

#include "control/allocation.h"
#include "sim/config.h"

#include <Eigen/Core>

#include <algorithm>

namespace skyprune::sim {

inline Eigen::Vector3d hoverTorqueAuthority_Nm(const RobotConfig& r, double gravity_mps2) {
  const RotorSpec& g = r.rotors;
  const double f_hover_N = r.mass_kg * gravity_mps2;
  const double F_bar = f_hover_N / 4.0;
  const double F_max = g.k_f * g.omega_max_radps * g.omega_max_radps;
  const double F_min = g.k_f * g.omega_min_radps * g.omega_min_radps;
  const double dF = std::min(F_max - F_bar, F_bar - F_min);
  const double a = g.halfSpan_m();
  return {4.0 * a * dF, 4.0 * a * dF, control::rotorYawAuthority_Nm(g, f_hover_N)};
}

}  // namespace skyprune::sim
