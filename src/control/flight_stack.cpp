#include "control/flight_stack.h"

#include "common/frames.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace skyprune::control {

namespace {

/// The step response weight of a first-order low-pass at cutoff_hz sampled every dt_s (1: no filter).
double lowPassAlpha(double cutoff_hz, double dt_s) {
  return cutoff_hz > 0.0 ? 1.0 - std::exp(-2.0 * M_PI * cutoff_hz * dt_s) : 1.0;
}

std::unique_ptr<AttitudeController> checked(std::unique_ptr<AttitudeController> law) {
  if (!law) throw std::invalid_argument("flight stack: no attitude controller");
  return law;
}

}  // namespace

FlightStack::FlightStack(const FlightStackConfig& c, std::unique_ptr<AttitudeController> law)
    : config_(c),
      law_(checked(std::move(law))),
      eso_{Eso(c.eso, 0, 1.0 / c.inertia_kgm2[0]), Eso(c.eso, 1, 1.0 / c.inertia_kgm2[1]),
           Eso(c.eso, 2, 1.0 / c.inertia_kgm2[2])},
      position_loop_(c.position),
      allocator_(c.rotors, c.ducts),
      contact_point_B_m_(c.contact_point_B_m),
      inertia_pivot_kgm2_(
          inertiaAboutPoint(c.inertia_kgm2.asDiagonal(), c.mass_kg, c.com_B_m - c.contact_point_B_m).diagonal()),
      lag_alpha_(c.motor_time_constant_s > 0.0 ? 1.0 - std::exp(-c.control_dt_s / c.motor_time_constant_s) : 1.0),
      gyro_alpha_(lowPassAlpha(c.gyro_cutoff_hz, c.control_dt_s)),
      tilt_alpha_(lowPassAlpha(c.tilt_ref_cutoff_hz, c.control_dt_s)),
      inertia_kgm2_(c.inertia_kgm2),
      maybe_landed_(c.landed_below_z_m.has_value()) {
  if (!(c.control_dt_s > 0.0)) throw std::invalid_argument("flight stack: control_dt_s must be > 0");
  if (c.position_divisor < 1) throw std::invalid_argument("flight stack: position_divisor must be >= 1");
  if (c.blade_contact_points_B_m.size() > 8 * sizeof(unsigned)) {
    throw std::invalid_argument("flight stack: more blade contact points than contact_blades has bits");
  }
  out_.rotor_omega_radps = RotorVector::Zero(static_cast<Eigen::Index>(c.rotors.size()));
}

double FlightStack::torquePointX_m() const {
  const double x_c = config_.com_B_m.x();
  return x_c + out_.contact_weight * (contact_point_B_m_.x() - x_c);
}

Eigen::Vector3d FlightStack::contactPointOf(unsigned contact_blades) const {
  const std::vector<Eigen::Vector3d>& points = config_.blade_contact_points_B_m;
  if (points.empty()) return config_.contact_point_B_m;
  if (contact_blades == 0) return points.front();
  // The blades in contact hold the arm together: it pivots about the middle of their contacts.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if ((contact_blades >> i) & 1u) {
      sum += points[i];
      ++n;
    }
  }
  return n == 0 ? points.front() : Eigen::Vector3d(sum / static_cast<double>(n));
}

AllocationMode FlightStack::allocationMode() const {
  return out_.contact_weight <= 0.0 ? AllocationMode::Free
         : out_.contact_weight >= 1.0 ? AllocationMode::Contact
                                      : AllocationMode::Blend;
}

const FlightCommands& FlightStack::update(const FlightReadings& in, const FlightTargets& targets, double t_s) {
  // Gyro low-pass at the control rate (PX4 filters its gyro the same way before the rate loop).
  gyro_filtered_B_radps_ =
      initialised_ ? Eigen::Vector3d(gyro_filtered_B_radps_ + gyro_alpha_ * (in.gyro_B_radps - gyro_filtered_B_radps_))
                   : in.gyro_B_radps;
  AttitudeObservation obs = observe(in.q_WB, t_s);
  // Land detector (as PX4's): until the position reading shows the robot off the ground, ground
  // contact torques are not a disturbance to learn, so observers and integrators restart every tick.
  if (maybe_landed_ && in.p_W_m.z() > *config_.landed_below_z_m) maybe_landed_ = false;
  if (!initialised_ || maybe_landed_) {
    resetTo(obs);
    initialised_ = true;
  }

  // The outer loop runs at its own (slower) rate; its output is held in between.
  if (tick_ % config_.position_divisor == 0) {
    PositionLoop::Input pin{};
    pin.p_W_m = in.p_W_m;
    pin.v_W_mps = in.v_W_mps;
    pin.p_ref_W_m = targets.p_ref_W_m;
    pin.v_ref_W_mps = targets.v_ref_W_mps;
    pin.a_ref_W_mps2 = targets.a_ref_W_mps2;
    pin.yaw_ref_rad = targets.yaw_rad;
    pin.roll_rad = obs.attitude_rad[0];
    pin.pitch_rad = obs.attitude_rad[1];
    pin.hold_xy = !targets.roll_pitch.has_value();
    position_out_ = position_loop_.update(pin, config_.control_dt_s * static_cast<double>(config_.position_divisor));
  }
  out_.attitude_ref = attitudeTargets(targets);
  if (config_.switching != AllocationSwitching::Off && law_->usesObserver()) switchFrame(in.contact_sensed, in.contact_blades);

  obs.reference_rad = out_.attitude_ref.angle_rad;
  obs.reference_rate_radps = out_.attitude_ref.rate_radps;
  obs.reference_accel_radps2 = out_.attitude_ref.accel_radps2;
  obs.contact_sensed = in.contact_sensed;
  out_.torque_B_Nm = attitudeTorque(obs);

  AllocatorInput ain{};
  ain.collective_N = position_out_.collective_N;
  ain.torque_Nm = out_.torque_B_Nm;
  ain.feed_N = targets.duct_feed_N;
  // A rotor failure the allocation knows of can leave the rotors short of yaw (a hexacopter without
  // one rotor makes none at all in hover): the ducts make it, pushing with the least feed whose
  // authority covers what is missing; the position loop holds against the push. Never without a
  // known failure, so a healthy robot's ducts stay as the mission asks.
  if (allocator_.rotorFailureKnown()) {
    ain.feed_N = std::max(ain.feed_N, allocator_.yawAssistFeed_N(ain.collective_N, out_.torque_B_Nm.z()));
  }
  ain.contact_weight = out_.contact_weight;
  ain.x_T_m = contact_point_B_m_.x();
  ain.x_com_m = config_.com_B_m.x();
  const AllocatorOutput aout = allocator_.update(ain);
  out_.rotor_omega_radps = aout.rotor_omega_radps;
  out_.duct_left_N = aout.duct_left_N;
  out_.duct_right_N = aout.duct_right_N;
  out_.collective_N = position_out_.collective_N;
  out_.gamma = aout.gamma;
  out_.saturated = aout.saturated;
  // What the controller believes it applies: the allocator's achieved torque through the nominal
  // motor lag (a model the controller owns, not the truth).
  applied_torque_Nm_ += lag_alpha_ * (aout.achieved_torque_Nm - applied_torque_Nm_);
  unallocated_torque_Nm_ = aout.unallocated_torque_Nm;
  ++tick_;
  return out_;
}

AttitudeObservation FlightStack::observe(const Eigen::Quaterniond& q_WB, double t_s) const {
  AttitudeObservation obs;
  obs.t_s = t_s;
  obs.dt_s = config_.control_dt_s;
  obs.q_WB = q_WB;
  obs.attitude_rad = eulerZyxFromQuaternion(q_WB);
  obs.gyro_B_radps = gyro_filtered_B_radps_;
  obs.rate_radps = eulerZyxRates(obs.attitude_rad, gyro_filtered_B_radps_);
  obs.inertia_kgm2 = inertia_kgm2_;
  obs.torque_limit_Nm = config_.torque_limit_Nm;
  obs.torque_centre_Nm = torque_centre_Nm_;
  obs.applied_torque_B_Nm = applied_torque_Nm_;
  obs.unallocated_torque_B_Nm = unallocated_torque_Nm_;
  obs.contact_weight = out_.contact_weight;
  return obs;
}

void FlightStack::resetTo(const AttitudeObservation& obs) {
  for (std::size_t i = 0; i < 3; ++i) {
    const auto axis = static_cast<Eigen::Index>(i);
    eso_[i].reset(obs.attitude_rad[axis], obs.rate_radps[axis], 0.0);
  }
  law_->reset(obs);
}

AttitudeTargets FlightStack::attitudeTargets(const FlightTargets& targets) {
  AttitudeTargets t;
  if (targets.roll_pitch) {
    t.angle_rad = {targets.roll_pitch->angle_rad[0], targets.roll_pitch->angle_rad[1], targets.yaw_rad};
    t.rate_radps = {targets.roll_pitch->rate_radps[0], targets.roll_pitch->rate_radps[1], targets.yaw_rate_radps};
    t.accel_radps2 = {targets.roll_pitch->accel_radps2[0], targets.roll_pitch->accel_radps2[1], targets.yaw_accel_radps2};
    return t;
  }
  // The position loop's tilt follows noisy position and velocity readings: smooth it before the
  // high-gain attitude law sees it.
  // While the feed loop flies the pitch (the ducts push, the blade stays near level), its pitch goes
  // through the same low-pass: the hand-over from the position loop's pitch is without a bump.
  const Eigen::Vector2d tilt(position_out_.roll_ref_rad,
                             targets.hold_pitch_level ? targets.feed_pitch_rad : position_out_.pitch_ref_rad);
  tilt_ref_rad_ = tilt_ref_initialised_ ? Eigen::Vector2d(tilt_ref_rad_ + tilt_alpha_ * (tilt - tilt_ref_rad_)) : tilt;
  tilt_ref_initialised_ = true;
  t.angle_rad = {tilt_ref_rad_[0], tilt_ref_rad_[1], targets.yaw_rad};
  t.rate_radps = {0.0, 0.0, targets.yaw_rate_radps};
  t.accel_radps2 = {0.0, 0.0, targets.yaw_accel_radps2};
  return t;
}

void FlightStack::switchFrame(bool contact_sensed, unsigned contact_blades) {
  // Allocation about the CoM, or about the contact point once the sensor reports contact
  // (docs/model.md section 7). The blended switch ramps in over blend_s as the kerf forms; it drops
  // out at once, since a separation frees the airframe in one step and keeping the pivot's model
  // (pitch gain x6.7) on a free airframe is what shakes it.
  const double target = contact_sensed ? 1.0 : 0.0;
  const double weight = out_.contact_weight;
  double next = target;
  if (config_.switching == AllocationSwitching::Blend && config_.blend_s > 0.0 && target > weight) {
    next = std::min(target, weight + config_.control_dt_s / config_.blend_s);
  }
  // The blades sensed in contact set the pivot (one blade: its contact point; several: the middle of
  // theirs). Free, the last pivot is kept: with no weight on it, it changes nothing.
  const double x_CT_old_m = contact_point_B_m_.x() - config_.com_B_m.x();
  bool moved = false;
  if (contact_sensed) {
    const Eigen::Vector3d point = contactPointOf(contact_blades);
    if (point != contact_point_B_m_) {
      contact_point_B_m_ = point;
      inertia_pivot_kgm2_ =
          inertiaAboutPoint(config_.inertia_kgm2.asDiagonal(), config_.mass_kg, config_.com_B_m - point).diagonal();
      moved = weight > 0.0;
    }
  }
  // From the CoM to the contact point along x_B.
  const double x_CT_m = contact_point_B_m_.x() - config_.com_B_m.x();
  if (next != weight || moved) {
    const Eigen::Vector3d inertia = (1.0 - next) * config_.inertia_kgm2 + next * inertia_pivot_kgm2_;
    // Same rotor output in the new frame: U_theta about the blended point = U_theta,CoM + lambda x_CT f
    // (and, when the pivot moves under a weight already on it, + lambda (x_CT' - x_CT) f).
    double pitch_offset_Nm = (next - weight) * x_CT_m * position_out_.collective_N;
    if (moved) pitch_offset_Nm += weight * (x_CT_m - x_CT_old_m) * position_out_.collective_N;
    const Eigen::Vector3d offset(0.0, pitch_offset_Nm, 0.0);
    // Without a bump (style: "switch without a bump"): the ESO's disturbance estimate shifts so that
    // the law's next output moves by exactly the offset, z3' = z3 + b0 u - b0' (u + offset).
    const Eigen::Vector3d b0_old = inertia_kgm2_.cwiseInverse();
    const Eigen::Vector3d b0_new = inertia.cwiseInverse();
    for (std::size_t i = 0; i < 3; ++i) {
      const auto axis = static_cast<Eigen::Index>(i);
      const Eso::Output z = eso_[i].state();
      const double u = last_torque_Nm_[axis];
      eso_[i].reset(z.angle_rad, z.rate_radps, z.disturbance_radps2 + b0_old[axis] * u - b0_new[axis] * (u + offset[axis]));
      eso_[i].setB0(b0_new[axis]);
    }
    inertia_kgm2_ = inertia;
    last_torque_Nm_ += offset;
    applied_torque_Nm_ += offset;
    out_.contact_weight = next;
  }
  // Centre of the torque limits: the frame's offset (pitch lambda x_CT f about the contact), so the
  // clamp bounds what the rotors are asked beyond holding the pivot. About the CoM it stays centred
  // on zero: the x_CoM f that equal thrusts give there (1.5 N m for the default tool) is small
  // against the 33 N m of pitch authority and is not re-centred.
  torque_centre_Nm_ = Eigen::Vector3d(0.0, out_.contact_weight * x_CT_m * position_out_.collective_N, 0.0);
}

Eigen::Vector3d FlightStack::attitudeTorque(AttitudeObservation& obs) {
  // The observer runs for every law: the ESO-NFTSM feeds on it; for the baselines it only watches,
  // which is how the telemetry shows the disturbance they leave uncompensated.
  obs.inertia_kgm2 = inertia_kgm2_;
  obs.applied_torque_B_Nm = applied_torque_Nm_;
  obs.torque_centre_Nm = torque_centre_Nm_;
  obs.contact_weight = out_.contact_weight;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto axis = static_cast<Eigen::Index>(i);
    const Eso::Output z = eso_[i].update({obs.attitude_rad[axis], applied_torque_Nm_[axis]}, config_.control_dt_s);
    out_.eso_disturbance_radps2[axis] = z.disturbance_radps2;
    out_.eso_rate_radps[axis] = z.rate_radps;
  }
  obs.eso_disturbance_radps2 = out_.eso_disturbance_radps2;
  obs.eso_rate_radps = out_.eso_rate_radps;
  const Eigen::Vector3d torque_Nm = law_->update(obs);
  // A NaN passes the clamp below and breaks the allocator's invariants: a numerical failure of the
  // law (the run ends with a reason), never an input to the mixer.
  if (!torque_Nm.allFinite()) throw std::runtime_error("non-finite torque command");
  last_torque_Nm_ =
      torque_Nm.cwiseMax(torque_centre_Nm_ - config_.torque_limit_Nm).cwiseMin(torque_centre_Nm_ + config_.torque_limit_Nm);
  return last_torque_Nm_;
}

}  // namespace skyprune::control
