#include "sim/attitude_stack.h"

#include "control/math_util.h"
#include "physics/frames.h"

#include <cassert>

namespace skyprune::sim {

control::EsoConfig toEsoConfig(const EsoSection& s, int axis) {
  control::EsoConfig c;
  c.type = s.type == "linear" ? control::EsoConfig::Type::Linear : control::EsoConfig::Type::Nonlinear;
  c.bandwidth_radps = s.bandwidth_radps[axis];
  c.alpha1 = s.alpha1;
  c.alpha2 = s.alpha2;
  c.delta = s.delta;
  return c;
}

control::NftsmConfig toNftsmConfig(const NftsmSection& s, int axis) {
  control::NftsmConfig c;
  c.k1 = s.k1[axis];
  c.g1 = s.g1[axis];
  c.k2 = s.k2[axis];
  c.g2 = s.g2[axis];
  c.epsilon = s.epsilon[axis];
  c.k = s.k[axis];
  c.phi = s.phi[axis];
  return c;
}

control::MpcConfig toMpcConfig(const MpcSection& s) {
  control::MpcConfig c;
  c.horizon_s = s.horizon_s;
  c.q_angle = s.q_angle;
  c.q_rate = s.q_rate;
  c.r = s.r;
  return c;
}

control::Px4PidConfig toPx4Config(const PidSection& s) {
  control::Px4PidConfig c;
  c.attitude_p = s.attitude_p;
  c.yaw_weight = s.yaw_weight;
  c.rate_p = s.rate_p;
  c.rate_i = s.rate_i;
  c.rate_d = s.rate_d;
  c.integrator_limit = s.integrator_limit;
  c.rate_max_radps = s.rate_max_radps;
  return c;
}

namespace {
Eigen::Vector3d inverse(const Eigen::Vector3d& J) { return J.cwiseInverse(); }
}  // namespace

AttitudeStack::AttitudeStack(const ControllerConfig& c, const Eigen::Vector3d& inertia_nominal_kgm2,
                             const Eigen::Vector3d& torque_limit_Nm)
    : type_(c.type == "mpc" ? Type::Mpc : c.type == "pid" ? Type::Pid : Type::Nftsm),
      b0_(inverse(inertia_nominal_kgm2)),
      torque_limit_Nm_(torque_limit_Nm),
      eso_{control::Eso(toEsoConfig(c.eso, 0), b0_[0]), control::Eso(toEsoConfig(c.eso, 1), b0_[1]),
           control::Eso(toEsoConfig(c.eso, 2), b0_[2])} {
  const double dt_s = 1.0 / c.rate_hz;
  switch (type_) {
    case Type::Nftsm:
      for (int i = 0; i < 3; ++i) nftsm_.emplace_back(toNftsmConfig(c.nftsm, i));
      break;
    case Type::Mpc:
      for (int i = 0; i < 3; ++i) {
        mpc_.emplace_back(toMpcConfig(c.mpc), inertia_nominal_kgm2[i], dt_s, -torque_limit_Nm[i], torque_limit_Nm[i]);
      }
      break;
    case Type::Pid:
      px4_att_.emplace(toPx4Config(c.pid));
      px4_rate_.emplace(toPx4Config(c.pid), torque_limit_Nm);
      break;
  }
}

void AttitudeStack::reset(const AttitudeReadings& r) {
  for (int i = 0; i < 3; ++i) eso_[static_cast<std::size_t>(i)].reset(r.euler_rad[i], r.euler_rate_radps[i], 0.0);
  for (control::MpcAxis& m : mpc_) m.reset();
  if (px4_rate_) px4_rate_->reset();
}

void AttitudeStack::setInertia(const Eigen::Vector3d& inertia_kgm2) {
  b0_ = inverse(inertia_kgm2);
  for (int i = 0; i < 3; ++i) eso_[static_cast<std::size_t>(i)].setB0(b0_[i]);
}

void AttitudeStack::switchModel(const Eigen::Vector3d& inertia_kgm2, const Eigen::Vector3d& offset_Nm) {
  const Eigen::Vector3d b0_new = inverse(inertia_kgm2);
  for (int i = 0; i < 3; ++i) {
    control::Eso& eso = eso_[static_cast<std::size_t>(i)];
    const control::Eso::Output z = eso.state();
    const double u = last_torque_Nm_[i];
    eso.reset(z.angle_rad, z.rate_radps, z.disturbance_radps2 + b0_[i] * u - b0_new[i] * (u + offset_Nm[i]));
    eso.setB0(b0_new[i]);
  }
  b0_ = b0_new;
  last_torque_Nm_ += offset_Nm;
}

AttitudeCommand AttitudeStack::update(const AttitudeReadings& r, const AttitudeTargets& t,
                                      const Eigen::Vector3d& applied_torque_B_Nm,
                                      const Eigen::Vector3d& unallocated_torque_B_Nm, double dt_s) {
  AttitudeCommand cmd;
  for (int i = 0; i < 3; ++i) {
    const auto axis = static_cast<std::size_t>(i);
    const control::Eso::Output z = eso_[axis].update({r.euler_rad[i], applied_torque_B_Nm[i]}, dt_s);
    cmd.eso_disturbance_radps2[i] = z.disturbance_radps2;
    cmd.eso_rate_radps[i] = z.rate_radps;
  }
  switch (type_) {
    case Type::Nftsm:
      for (int i = 0; i < 3; ++i) {
        control::NftsmAxis::Input in{};
        in.angle_rad = r.euler_rad[i];
        in.rate_radps = r.euler_rate_radps[i];
        in.angle_ref_rad = t.angle_rad[i];
        in.rate_ref_radps = t.rate_radps[i];
        in.accel_ref_radps2 = t.accel_radps2[i];
        in.disturbance_radps2 = cmd.eso_disturbance_radps2[i];
        in.b0 = b0_[i];
        cmd.torque_B_Nm[i] = nftsm_[static_cast<std::size_t>(i)].update(in).u;
      }
      break;
    case Type::Mpc:
      for (int i = 0; i < 3; ++i) {
        // The MPC works on the error, so a yaw reference across +-pi stays a small step.
        const double angle_ref = r.euler_rad[i] + control::wrapAngle(t.angle_rad[i] - r.euler_rad[i]);
        cmd.torque_B_Nm[i] =
            mpc_[static_cast<std::size_t>(i)].update({r.euler_rad[i], r.euler_rate_radps[i], angle_ref, t.rate_radps[i]}).u;
      }
      break;
    case Type::Pid: {
      const Eigen::Quaterniond q_ref = quaternionFromEulerZyx(t.angle_rad);
      const Eigen::Vector3d rate_sp = px4_att_->update(r.q_WB, q_ref) + t.rate_radps;
      cmd.torque_B_Nm = px4_rate_->update({r.gyro_B_radps, rate_sp, unallocated_torque_B_Nm}, dt_s);
      break;
    }
  }
  cmd.torque_B_Nm =
      cmd.torque_B_Nm.cwiseMax(torque_centre_Nm_ - torque_limit_Nm_).cwiseMin(torque_centre_Nm_ + torque_limit_Nm_);
  last_torque_Nm_ = cmd.torque_B_Nm;
  return cmd;
}

}  // namespace skyprune::sim
