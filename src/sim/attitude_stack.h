// The three attitude controllers behind one interface, so the loop can fly any of them.
//
// Every stack runs one ESO per axis. For ESO-NFTSM the estimate feeds the control law; for the
// MPC and PID baselines the observers only watch (their estimate is logged, never used), which is
// how the telemetry shows the disturbance those controllers leave uncompensated.
#pragma once

#include "control/eso.h"
#include "control/mpc.h"
#include "control/nftsm.h"
#include "control/px4_pid.h"
#include "sim/config.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <optional>

namespace skyprune::sim {

struct AttitudeReadings {
  Eigen::Quaterniond q_WB;        ///< attitude sensor
  Eigen::Vector3d euler_rad;      ///< the same as ZYX [roll, pitch, yaw]
  Eigen::Vector3d gyro_B_radps;   ///< gyro
  Eigen::Vector3d euler_rate_radps;  ///< gyro turned into ZYX Euler rates at the measured attitude
};

struct AttitudeTargets {
  Eigen::Vector3d angle_rad = Eigen::Vector3d::Zero();   ///< [roll, pitch, yaw] references
  Eigen::Vector3d rate_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_radps2 = Eigen::Vector3d::Zero();
};

struct AttitudeCommand {
  Eigen::Vector3d torque_B_Nm = Eigen::Vector3d::Zero();
  Eigen::Vector3d eso_disturbance_radps2 = Eigen::Vector3d::Zero();  ///< z3 per axis
  Eigen::Vector3d eso_rate_radps = Eigen::Vector3d::Zero();          ///< z2 per axis
};

class AttitudeStack {
 public:
  /// inertia_nominal_kgm2: what the controller believes (the robot file's J).
  AttitudeStack(const ControllerConfig& c, const Eigen::Vector3d& inertia_nominal_kgm2,
                const Eigen::Vector3d& torque_limit_Nm);
  /// Resets observers to the first readings.
  void reset(const AttitudeReadings& r);
  /// One control tick. applied_torque_B_Nm: what the allocator achieved last tick (the ESO's u);
  /// unallocated_torque_B_Nm: what it could not (anti-windup).
  AttitudeCommand update(const AttitudeReadings& r, const AttitudeTargets& t,
                         const Eigen::Vector3d& applied_torque_B_Nm,
                         const Eigen::Vector3d& unallocated_torque_B_Nm, double dt_s);
  /// Input gains b0 = 1/J per axis (changes when the allocation moves to the contact point).
  void setInertia(const Eigen::Vector3d& inertia_kgm2);
  /// Moves the law to another model without a bump (style: "switch without a bump"): per-axis
  /// inertia J (b0 = 1/J), and the torque offset the new allocation frame needs for the same
  /// actuator output (pitch: d(lambda) x_T f). The ESO's disturbance estimate is shifted so that the
  /// law's next output moves by exactly that offset: z3' = z3 + b0 u - b0' (u + offset).
  void switchModel(const Eigen::Vector3d& inertia_kgm2, const Eigen::Vector3d& offset_Nm);
  /// Centre of the torque limits: the allocation frame's offset (pitch lambda x_T f about the
  /// contact), so the clamp bounds what the rotors are asked beyond holding the pivot.
  void setTorqueCentre(const Eigen::Vector3d& centre_Nm) { torque_centre_Nm_ = centre_Nm; }
  /// Whether this stack is the ESO-NFTSM one (the allocation switch is designed for it).
  bool usesObserver() const { return type_ == Type::Nftsm; }
  const Eigen::Vector3d& b0() const { return b0_; }

 private:
  enum class Type { Nftsm, Mpc, Pid };
  Type type_;
  Eigen::Vector3d b0_;
  Eigen::Vector3d torque_limit_Nm_;
  Eigen::Vector3d last_torque_Nm_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_centre_Nm_ = Eigen::Vector3d::Zero();
  std::array<control::Eso, 3> eso_;
  std::vector<control::NftsmAxis> nftsm_;
  std::vector<control::MpcAxis> mpc_;
  std::optional<control::Px4AttitudeP> px4_att_;
  std::optional<control::Px4RatePid> px4_rate_;
};

control::EsoConfig toEsoConfig(const EsoSection& s, int axis);
control::NftsmConfig toNftsmConfig(const NftsmSection& s, int axis);
control::MpcConfig toMpcConfig(const MpcSection& s);
control::Px4PidConfig toPx4Config(const PidSection& s);

}  // namespace skyprune::sim
