// What the robot file's numbers give the flight stack: the nominal rigid body (airframe with the saw
// blade it carries) and the torque each axis has at hover.
#pragma once

#include "control/allocation.h"
#include "sim/config.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

namespace skyprune::sim {

/// The nominal model the controllers fly: mass, centre of mass in B and principal inertia about that
/// centre (diagonal of the full tensor; the products, about 0.02 kg m^2 x-z for the default robot,
/// are dropped as the pivot's are, docs/model.md section 7).
struct NominalBody {
  double mass_kg;
  Eigen::Vector3d com_B_m;
  Eigen::Vector3d inertia_kgm2;
};

/// A blade's spin axis in B, unit length (SawConfig::spin_axis_B; validated at load).
inline Eigen::Vector3d spinAxis_B(const SawConfig& saw) {
  return saw.spin_axis_B == Eigen::Vector3d::UnitZ() ? Eigen::Vector3d::UnitZ() : saw.spin_axis_B.normalized();
}
/// Where a blade's rim points forward: x_B projected onto the blade plane, unit (x_B itself for a
/// blade whose axis is normal to x_B, as every level one).
inline Eigen::Vector3d rimDirection_B(const SawConfig& saw) {
  const Eigen::Vector3d a = spinAxis_B(saw);
  const double along = a.x();
  if (along == 0.0) return Eigen::Vector3d::UnitX();
  return (Eigen::Vector3d::UnitX() - along * a).normalized();
}
/// The blade's rim straight ahead of its centre: centre + R rimDirection_B, m in B.
inline Eigen::Vector3d rimPoint_B_m(const SawConfig& saw) {
  return saw.blade_centre_m + saw.blade.blade_radius_m * rimDirection_B(saw);
}
/// Each blade's contact point in B for the allocation's switch, blade 0 first: the robot file's
/// contact_point_m is blade 0's; blade i's is it moved by the offset of blade i's rim point from
/// blade 0's (so a blade 4 mm below another meets the branch 4 mm lower). Empty without saws.
inline std::vector<Eigen::Vector3d> bladeContactPoints_B_m(const RobotConfig& r) {
  std::vector<Eigen::Vector3d> out;
  if (r.saws.empty()) return out;
  out.push_back(r.contact_point_m);
  const Eigen::Vector3d rim0 = rimPoint_B_m(r.saws.front());
  for (std::size_t i = 1; i < r.saws.size(); ++i) out.push_back(r.contact_point_m + (rimPoint_B_m(r.saws[i]) - rim0));
  return out;
}

/// The airframe alone (the robot file's mass and inertia, about B's origin), or with the saw blades
/// it carries (with_saw: cut missions and jobs, where each blade is a body on its hinge): each
/// blade's mass at its centre, its inertia a disc's (J about the axis, J/2 about diameters, as the
/// simulated body), all moved to the joint centre of mass by the parallel-axis theorem.
inline NominalBody nominalBody(const RobotConfig& r, bool with_saw) {
  if (!with_saw || r.saws.empty()) return {r.mass_kg, Eigen::Vector3d::Zero(), r.inertia_kgm2};
  double m = r.mass_kg;
  for (const SawConfig& saw : r.saws) m += saw.blade_mass_kg;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const SawConfig& saw : r.saws) c += (saw.blade_mass_kg / m) * saw.blade_centre_m;
  Eigen::Matrix3d J_c = control::inertiaAboutPoint(r.inertia_kgm2.asDiagonal(), r.mass_kg, -c);
  for (const SawConfig& saw : r.saws) {
    const double J = saw.motor.inertia_kgm2;
    Eigen::Matrix3d J_blade = Eigen::Vector3d(J / 2.0, J / 2.0, J).asDiagonal();
    if (saw.spin_axis_B != Eigen::Vector3d::UnitZ()) {  // a tilted disc: its tensor turned with its axis
      const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), spinAxis_B(saw)).toRotationMatrix();
      J_blade = R * J_blade * R.transpose();
    }
    J_c += control::inertiaAboutPoint(J_blade, saw.blade_mass_kg, saw.blade_centre_m - c);
  }
  return {m, c, J_c.diagonal()};
}

/// The torque each axis has alone at hover (N m): roll, pitch, yaw, from the rotor geometry
/// (control::RotorMixer::torqueAuthority_Nm; on the x4 4 a min(F_max - F_bar, F_bar - F_min) for
/// roll and pitch).
inline Eigen::Vector3d hoverTorqueAuthority_Nm(const RobotConfig& r, double gravity_mps2, double mass_kg) {
  return control::RotorMixer(r.rotors.rotors()).torqueAuthority_Nm(mass_kg * gravity_mps2);
}
inline Eigen::Vector3d hoverTorqueAuthority_Nm(const RobotConfig& r, double gravity_mps2) {
  return hoverTorqueAuthority_Nm(r, gravity_mps2, r.mass_kg);
}

/// The motor lag the controller assumes: the rotors' time constant (their mean where they differ).
inline double nominalMotorTimeConstant_s(const RotorsConfig& rotors) {
  const std::vector<RotorSpec> all = rotors.rotors();
  double sum_s = 0.0;
  bool identical = true;
  for (const RotorSpec& r : all) {
    sum_s += r.time_constant_s;
    identical = identical && r.time_constant_s == all.front().time_constant_s;
  }
  return identical ? all.front().time_constant_s : sum_s / static_cast<double>(all.size());
}

/// The rotors' electrical power at hover with nominal mass m (W of shaft power k_m w^3 each, every
/// rotor carrying m g / N), before the motor-and-ESC efficiency.
inline double hoverShaftPower_W(const RotorsConfig& rotors, double mass_kg, double gravity_mps2) {
  const std::vector<RotorSpec> all = rotors.rotors();
  const auto n = static_cast<double>(all.size());
  const RotorSpec& r0 = all.front();
  bool identical = true;
  for (const RotorSpec& r : all) identical = identical && r.k_f == r0.k_f && r.k_m == r0.k_m;
  if (identical) {  // N k_m w^3 with one w
    const double hover_radps = std::sqrt(mass_kg * gravity_mps2 / (n * r0.k_f));
    return n * r0.k_m * std::pow(hover_radps, 3);
  }
  double sum_W = 0.0;
  for (const RotorSpec& r : all) sum_W += r.k_m * std::pow(std::sqrt(mass_kg * gravity_mps2 / (n * r.k_f)), 3);
  return sum_W;
}

}  // namespace skyprune::sim
