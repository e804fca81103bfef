#include "sim/telemetry.h"

#include <stdexcept>

namespace skyprune::sim {

namespace {
constexpr const char* kHeader =
    "t_s,phase,roll_rad,pitch_rad,yaw_rad,roll_ref_rad,pitch_ref_rad,yaw_ref_rad,p_radps,q_radps,r_radps,"
    "x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,rotor1_radps,rotor2_radps,rotor3_radps,rotor4_radps,"
    "duct_left_N,duct_right_N,torque_cmd_x_Nm,torque_cmd_y_Nm,torque_cmd_z_Nm,"
    "eso_dist_roll_radps2,eso_dist_pitch_radps2,eso_dist_yaw_radps2,dist_true_roll_radps2,dist_true_pitch_radps2,"
    "dist_true_yaw_radps2,"
    "allocation_mode,saw_contact,cut_depth_m,cutting_force_N,feed_force_N,blade_speed_radps,saw_state,"
    "collective_N,dist_torque_x_Nm,dist_torque_y_Nm,dist_torque_z_Nm,yaw_split_gamma,saturated,"
    "saw_contact_sensed,blade_tilt_rad,saw_current_A\n";
}  // namespace

TelemetryWriter::TelemetryWriter(const std::filesystem::path& final_path)
    : final_path_(final_path), tmp_path_(final_path.string() + ".tmp") {
  file_ = std::fopen(tmp_path_.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error(tmp_path_.string() + ": cannot open for writing");
  std::fputs(kHeader, file_);
}

TelemetryWriter::~TelemetryWriter() {
  if (file_ != nullptr) {
    std::fclose(file_);
    std::filesystem::remove(tmp_path_);
  }
}

void TelemetryWriter::write(const TelemetryRow& r) {
  std::fprintf(file_, "%.4f,%s", r.t_s, r.phase);
  auto v3 = [&](const Eigen::Vector3d& v) { std::fprintf(file_, ",%.7g,%.7g,%.7g", v[0], v[1], v[2]); };
  v3(r.euler_rad);
  v3(r.euler_ref_rad);
  v3(r.w_B_radps);
  v3(r.p_W_m);
  v3(r.v_W_mps);
  std::fprintf(file_, ",%.6g,%.6g,%.6g,%.6g", r.rotor_radps[0], r.rotor_radps[1], r.rotor_radps[2], r.rotor_radps[3]);
  std::fprintf(file_, ",%.6g,%.6g", r.duct_left_N, r.duct_right_N);
  v3(r.torque_cmd_Nm);
  v3(r.eso_dist);
  v3(r.dist_true);
  std::fprintf(file_, ",%s,%d,%.6g,%.6g,%.6g,%.6g,%s", control::toString(r.allocation_mode), r.saw_contact, r.cut_depth_m,
               r.cutting_force_N, r.feed_force_N, r.blade_speed_radps, nameOf(cutting::kSawStateNames, r.saw_state));
  std::fprintf(file_, ",%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%.6g,%.6g\n", r.collective_N, r.disturbance_torque_x_Nm,
               r.disturbance_torque_y_Nm, r.disturbance_torque_z_Nm, r.gamma, r.saturated, r.contact_sensed,
               r.blade_tilt_rad, r.motor_current_A);
}

void TelemetryWriter::close() {
  if (file_ == nullptr) return;
  const bool ok = std::fflush(file_) == 0 && std::ferror(file_) == 0;
  std::fclose(file_);
  file_ = nullptr;
  if (!ok) throw std::runtime_error(tmp_path_.string() + ": write failed");
  std::filesystem::rename(tmp_path_, final_path_);
}

}  // namespace skyprune::sim
