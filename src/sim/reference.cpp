#include "sim/reference.h"

#include <cmath>

namespace skyprune::sim {

AxisTarget evaluateReference(const AxisReference& r, double t_s) {
  AxisTarget out;
  out.angle_rad = r.offset_rad;
  if (r.type == "constant") {
    out.angle_rad += r.value_rad;
  } else if (r.type == "step") {
    if (t_s >= r.at_s) out.angle_rad += r.value_rad;
  } else if (r.type == "sine") {
    const double w = 2.0 * M_PI * r.frequency_hz;
    out.angle_rad += r.amplitude_rad * std::sin(w * t_s + r.phase_rad);
    out.rate_radps = r.amplitude_rad * w * std::cos(w * t_s + r.phase_rad);
    out.accel_radps2 = -r.amplitude_rad * w * w * std::sin(w * t_s + r.phase_rad);
  }
  return out;
}

Eigen::Vector3d disturbanceTorque_B(const DisturbanceConfig& d, double t_s) {
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  for (const TorqueStep& s : d.torque_steps) {
    if (t_s >= s.start_s && t_s < s.end_s) tau += s.torque_Nm;
  }
  for (const TorqueSine& s : d.torque_sines) {
    if (t_s >= s.start_s && t_s < s.end_s) {
      tau += s.amplitude_Nm * std::sin(2.0 * M_PI * s.frequency_hz * (t_s - s.start_s) + s.phase_rad);
    }
  }
  return tau;
}

}  // namespace skyprune::sim
