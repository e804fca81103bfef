// Outer position/velocity loop that turns a position reference into roll/pitch references and a
// collective thrust (docs/model.md §5 last bullet; not part of the paper, but needed to fly).
//
// Frames: world W z up (gravity -g e3), body B FLU, ZYX Euler angles (yaw psi, pitch theta,
// roll phi). With R_WB = Rz(psi) Ry(theta) Rx(phi) the thrust axis is
// R_WB e3 = Rz(psi) [cos(phi) sin(theta), -sin(phi), cos(phi) cos(theta)]: positive pitch
// accelerates along +x_B, positive roll along -y_B.
// Structure as the PX4 multicopter position controller: P on position -> velocity setpoint
// (limited), PI on velocity -> acceleration (limited, integrator frozen while the output is limited
// in the direction of the error), acceleration -> tilt, collective f = m (g + a_z)/(cos phi cos theta).
#pragma once

#include <Eigen/Core>

namespace skyprune::control {

struct PositionLoopConfig {
  double mass_kg = 9.0;
  double gravity_mps2 = 9.81;
  Eigen::Vector3d pos_p{1.0, 1.0, 1.5};  // 1/s
  Eigen::Vector3d vel_p{2.0, 2.0, 4.0};  // 1/s
  Eigen::Vector3d vel_i{0.4, 0.4, 1.0};  // 1/s^2
  double max_speed_xy_mps = 2.0, max_speed_z_mps = 1.5;
  double max_tilt_rad = 0.35;      // limit on the commanded tilt, (0, pi/2)
  double max_accel_z_mps2 = 4.0;   // |a_z| limit, (0, g]
  void validate() const;           // throws std::invalid_argument naming the key ("position_loop.*")
};

class PositionLoop {
 public:
  struct Input {
    Eigen::Vector3d p_W_m, v_W_mps;                     // measured position and velocity
    Eigen::Vector3d p_ref_W_m, v_ref_W_mps, a_ref_W_mps2;  // reference and its feed-forwards
    double yaw_ref_rad;
    double roll_rad, pitch_rad;  // measured attitude, for the tilt compensation of the thrust
    bool hold_xy;  // false: only altitude is controlled; roll/pitch refs are then 0 and the
                   // caller supplies its own (the xy integrator is held at its value)
  };
  struct Output {
    double roll_ref_rad, pitch_ref_rad, yaw_ref_rad;
    double collective_N;               // total rotor lift, >= 0
    Eigen::Vector3d accel_cmd_W_mps2;  // commanded acceleration (xy zero when !hold_xy)
  };

  explicit PositionLoop(const PositionLoopConfig& c);  // throws std::invalid_argument on a bad config
  Output update(const Input& in, double dt_s);         // dt_s > 0
  void reset();

  const Eigen::Vector3d& velocityIntegral() const { return vel_int_; }  // m/s^2

 private:
  PositionLoopConfig config_;
  Eigen::Vector3d vel_int_ = Eigen::Vector3d::Zero();
};

}  // namespace skyprune::control
