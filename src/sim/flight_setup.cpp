#include "sim/flight_setup.h"

#include "control/builtin_controllers.h"
#include "sim/controller_plugin.h"
#include "sim/missions/mission.h"
#include "sim/robot_geometry.h"

#include <cmath>

namespace skyprune::sim {

control::FlightStackConfig flightStackConfig(const Scenario& s, double control_dt_s, double rest_z_m) {
  const ControllerConfig& c = s.controller;
  control::FlightStackConfig f;
  f.control_dt_s = control_dt_s;
  f.position_divisor = static_cast<int>(std::max<long long>(1, std::llround(c.rate_hz / c.position.rate_hz)));
  f.gyro_cutoff_hz = c.gyro_cutoff_hz;
  f.tilt_ref_cutoff_hz = c.position.attitude_ref_cutoff_hz;
  f.motor_time_constant_s = c.eso.actuator_lag_model ? nominalMotorTimeConstant_s(s.robot.rotors) : 0.0;
  // The nominal model includes the tool the robot carries (the blade on its hinge), so hover and the
  // advance need no steady torque or thrust that the observers and integrators would have to learn.
  const NominalBody body = nominalBody(s);
  f.inertia_kgm2 = body.inertia_kgm2;
  f.mass_kg = body.mass_kg;
  f.com_B_m = body.com_B_m;
  f.contact_point_B_m = s.robot.contact_point_m;
  f.blade_contact_points_B_m = bladeContactPoints_B_m(s.robot);
  f.switching = carriesSaw(s) ? s.allocation_switching : control::AllocationSwitching::Off;
  f.blend_s = s.allocation_blend_s;
  f.torque_limit_Nm = hoverTorqueAuthority_Nm(s.robot, s.physics.gravity_mps2, body.mass_kg);
  f.eso = c.eso;
  f.rotors = s.robot.rotors.rotors();
  f.ducts = s.robot.ducts;
  f.position.mass_kg = body.mass_kg;
  f.position.gravity_mps2 = s.physics.gravity_mps2;
  f.position.pos_p = c.position.pos_p;
  f.position.vel_p = c.position.vel_p;
  f.position.vel_i = c.position.vel_i;
  f.position.max_speed_xy_mps = c.position.max_speed_xy_mps;
  f.position.max_speed_z_mps = c.position.max_speed_z_mps;
  f.position.max_tilt_rad = c.position.max_tilt_deg * M_PI / 180.0;
  if (s.initial.on_ground) f.landed_below_z_m = rest_z_m + 0.1;
  return f;
}

std::unique_ptr<control::AttitudeController> makeAttitudeController(const Scenario& s) {
  const ControllerConfig& c = s.controller;
  const control::ControllerContext context = controllerContext(s);
  if (c.type == ControllerType::Plugin) return makePluginController(c.plugin, context, c.plugin_params);
  if (c.type == ControllerType::Mpc) return std::make_unique<control::MpcAttitudeController>(c.mpc, context);
  if (c.type == ControllerType::Pid) return std::make_unique<control::PidAttitudeController>(c.pid, context);
  return std::make_unique<control::NftsmAttitudeController>(c.nftsm);
}

std::unique_ptr<control::FlightStack> makeFlightStack(const Scenario& s, double control_dt_s, double rest_z_m,
                                                      std::unique_ptr<control::AttitudeController> law) {
  if (!law) law = makeAttitudeController(s);
  return std::make_unique<control::FlightStack>(flightStackConfig(s, control_dt_s, rest_z_m), std::move(law));
}

bool carriesSaw(const Scenario& s) { return missionKind(s.mission.type).carries_saw; }

MissionPoint missionPoint(const MissionConfig& m, double t_s, bool path) {
  MissionPoint out{m.hover_point_m, Eigen::Vector3d::Zero(), false};
  if (!path || t_s < m.path_start_s) return out;
  const Eigen::Vector3d d = m.path_end_m - m.hover_point_m;
  const double length_m = d.norm();
  if (length_m <= 0.0) return out;
  const double s_m = (t_s - m.path_start_s) * m.path_speed_mps;
  if (s_m >= length_m) {
    out.p_W_m = m.path_end_m;
    return out;
  }
  out.p_W_m = m.hover_point_m + d * (s_m / length_m);
  out.v_W_mps = d / length_m * m.path_speed_mps;
  out.moving = true;
  return out;
}

}  // namespace skyprune::sim
