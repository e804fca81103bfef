// Body drag in the air mass and the wind that moves it (docs/model.md section 2, "body drag").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace skyprune::physics {

struct DragParams {
  Eigen::Vector3d linear_Nspm{0.25, 0.25, 0.4};       ///< per body axis
  Eigen::Vector3d quadratic_Ns2pm2{0.15, 0.15, 0.3};  ///< per body axis
  Eigen::Vector3d angular_Nmspr{0.02, 0.02, 0.02};    ///< rotational damping
};

/// Wind velocity in W at time t: mean plus a sinusoidal gust.
struct WindField {
  Eigen::Vector3d mean_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d gust_amplitude_W_mps = Eigen::Vector3d::Zero();
  double gust_frequency_hz = 0.5;
  Eigen::Vector3d at(double t_s) const {
    return mean_W_mps + gust_amplitude_W_mps * std::sin(2.0 * M_PI * gust_frequency_hz * t_s);
  }
};

/// Drag force in B from the air-relative velocity expressed in B: -(c1 v + c2 |v| v) per axis.
inline Eigen::Vector3d dragForce_B(const DragParams& p, const Eigen::Vector3d& v_air_B_mps) {
  return -(p.linear_Nspm.cwiseProduct(v_air_B_mps) +
           p.quadratic_Ns2pm2.cwiseProduct(v_air_B_mps.cwiseAbs().cwiseProduct(v_air_B_mps)));
}

/// Rotational damping torque in B.
inline Eigen::Vector3d dragTorque_B(const DragParams& p, const Eigen::Vector3d& w_WB_B_radps) {
  return -p.angular_Nmspr.cwiseProduct(w_WB_B_radps);
}

}  // namespace skyprune::physics
