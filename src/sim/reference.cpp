#include "sim/reference.h"

#include <cmath>

namespace skyprune::sim {

AxisTarget evaluateReference(const AxisReference& r, double t_s) {
  AxisTarget out;
  out.angle_rad = r.offset_rad;
  if (r.type == ReferenceType::Constant) {
    out.angle_rad += r.value_rad;
  } else if (r.type == ReferenceType::Step) {
    if (t_s >= r.at_s) out.angle_rad += r.value_rad;
  } else if (r.type == ReferenceType::Sine) {
    const double w = 2.0 * M_PI * r.frequency_hz;
    // Envelope h(t) = smoothstep(t / T) eases the amplitude in, so the reference starts at rest.
    double h = 1.0, dh = 0.0, ddh = 0.0;
    if (r.fade_in_s > 0.0 && t_s < r.fade_in_s) {
      const double x = t_s / r.fade_in_s;
      const double T = r.fade_in_s;
      h = x * x * (3.0 - 2.0 * x);
      dh = 6.0 * x * (1.0 - x) / T;
      ddh = (6.0 - 12.0 * x) / (T * T);
    }
    const double sn = std::sin(w * t_s + r.phase_rad), cs = std::cos(w * t_s + r.phase_rad);
    const double A = r.amplitude_rad;
    out.angle_rad += A * h * sn;
    out.rate_radps = A * (dh * sn + h * w * cs);
    out.accel_radps2 = A * (ddh * sn + 2.0 * dh * w * cs - h * w * w * sn);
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
