// Attitude references and disturbance torques as functions of time (pure, analytic derivatives).
#pragma once

#include "sim/config.h"

#include <Eigen/Core>

namespace skyprune::sim {

/// Value, first and second derivative of one axis reference at t.
struct AxisTarget {
  double angle_rad = 0.0;
  double rate_radps = 0.0;
  double accel_radps2 = 0.0;
};

AxisTarget evaluateReference(const AxisReference& r, double t_s);

/// The scenario's disturbance torque in B at t (steps and sines summed).
Eigen::Vector3d disturbanceTorque_B(const DisturbanceConfig& d, double t_s);

}  // namespace skyprune::sim
