// The robot file's rotor and duct numbers as the allocator's geometry (control/allocation.h): one
// conversion, for the loop and for the benchmarks.
#pragma once

#include "control/allocation.h"
#include "sim/config.h"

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

}  // namespace skyprune::sim
