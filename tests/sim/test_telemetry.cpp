// TelemetryWriter formats numbers with std::to_chars: the bytes must be those of the printf formats
// of the output contract (%.4f for t_s, %.7g for the vector columns, %.6g for the rest).
#include "sim/telemetry.h"

#include "sim/cut_mission.h"
#include "sim/job_mission.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

using skyprune::sim::TelemetryRow;
using skyprune::sim::TelemetryWriter;

/// The row as the printf-based writer formatted it.
std::string printfRow(const TelemetryRow& r) {
  std::string out;
  char buf[1024];
  auto add = [&](int n) { out.append(buf, static_cast<std::size_t>(n)); };
  add(std::snprintf(buf, sizeof buf, "%.4f,%s", r.t_s, r.phase));
  auto v3 = [&](const Eigen::Vector3d& v) { add(std::snprintf(buf, sizeof buf, ",%.7g,%.7g,%.7g", v[0], v[1], v[2])); };
  v3(r.euler_rad);
  v3(r.euler_ref_rad);
  v3(r.w_B_radps);
  v3(r.p_W_m);
  v3(r.v_W_mps);
  add(std::snprintf(buf, sizeof buf, ",%.6g,%.6g,%.6g,%.6g", r.rotor_radps[0], r.rotor_radps[1], r.rotor_radps[2],
                    r.rotor_radps[3]));
  add(std::snprintf(buf, sizeof buf, ",%.6g,%.6g", r.duct_left_N, r.duct_right_N));
  v3(r.torque_cmd_Nm);
  v3(r.eso_dist);
  v3(r.dist_true);
  add(std::snprintf(buf, sizeof buf, ",%s,%d,%.6g,%.6g,%.6g,%.6g,%s", skyprune::control::toString(r.allocation_mode),
                    r.saw_contact, r.cut_depth_m, r.cutting_force_N, r.feed_force_N, r.blade_speed_radps,
                    nameOf(skyprune::cutting::kSawStateNames, r.saw_state)));
  add(std::snprintf(buf, sizeof buf, ",%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%.6g,%.6g", r.collective_N,
                    r.disturbance_torque_x_Nm, r.disturbance_torque_y_Nm, r.disturbance_torque_z_Nm, r.gamma,
                    r.saturated, r.contact_sensed, r.blade_tilt_rad, r.motor_current_A));
  add(std::snprintf(buf, sizeof buf, ",%d,%d,%d\n", skyprune::sim::phaseCode(r.phase),
                    static_cast<int>(r.allocation_mode), static_cast<int>(r.saw_state)));
  return out;
}

TEST(TelemetryWriterTest, BytesAreThoseOfThePrintfFormats) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mant(-10.0, 10.0);
  std::uniform_int_distribution<int> expo(-12, 12);
  const double specials[] = {0.0,
                             -0.0,
                             1.0,
                             -1.0,
                             0.5,
                             123456.5,
                             1234565.0,
                             9.9999995,
                             0.00001,
                             1e-5,
                             0.0001,
                             1e15,
                             -1e300,
                             5e-324,
                             std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN(),
                             -std::numeric_limits<double>::quiet_NaN()};
  std::size_t special = 0;
  auto value = [&]() {
    if (rng() % 3 == 0) return specials[special++ % std::size(specials)];
    return mant(rng) * std::pow(10.0, expo(rng));
  };
  std::vector<TelemetryRow> rows;
  for (int i = 0; i < 2000; ++i) {
    TelemetryRow r;
    r.t_s = i % 7 == 0 ? value() : 0.001 * i + (i % 3 == 0 ? 0.00005 : 0.0);
    r.phase = i % 2 == 0 ? "approach" : "cut";
    r.allocation_mode = static_cast<skyprune::control::AllocationMode>(i % 3);
    r.saw_state = static_cast<skyprune::cutting::SawState>(i % 7);
    for (Eigen::Vector3d* v : {&r.euler_rad, &r.euler_ref_rad, &r.w_B_radps, &r.p_W_m, &r.v_W_mps, &r.torque_cmd_Nm,
                               &r.eso_dist, &r.dist_true}) {
      *v = Eigen::Vector3d(value(), value(), value());
    }
    r.rotor_radps = Eigen::Vector4d(value(), value(), value(), value());
    for (double* d : {&r.duct_left_N, &r.duct_right_N, &r.cut_depth_m, &r.cutting_force_N, &r.feed_force_N,
                      &r.blade_speed_radps, &r.collective_N, &r.disturbance_torque_x_Nm, &r.disturbance_torque_y_Nm,
                      &r.disturbance_torque_z_Nm, &r.gamma, &r.blade_tilt_rad, &r.motor_current_A}) {
      *d = value();
    }
    r.saw_contact = i % 2;
    r.saturated = -i;
    r.contact_sensed = i * 1000;
    rows.push_back(r);
  }
  const auto path = std::filesystem::temp_directory_path() / ("skyprune_telemetry_" + std::to_string(getpid()) + ".csv");
  {
    TelemetryWriter w(path);
    for (const TelemetryRow& r : rows) w.write(r);
    w.close();
  }
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::string line;
    ASSERT_TRUE(std::getline(in, line)) << "row " << i;
    ASSERT_EQ(line + "\n", printfRow(rows[i])) << "row " << i;
  }
  std::filesystem::remove(path);
}

/// The last fields of a row: the text columns, then their codes as the reference's tables give them.
std::vector<std::string> lastFields(const TelemetryRow& r, bool job_columns, std::size_t n) {
  std::vector<skyprune::sim::TelemetryColumn> columns;
  if (job_columns) columns = {{"target", 0}, {"energy_Wh", 6}};
  const auto path = std::filesystem::temp_directory_path() / ("skyprune_codes_" + std::to_string(getpid()) + ".csv");
  {
    TelemetryWriter w(path, columns);
    w.write(r);
    w.close();
  }
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  std::filesystem::remove(path);
  std::vector<std::string> fields;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
  return {fields.end() - static_cast<std::ptrdiff_t>(n), fields.end()};
}

TEST(TelemetryWriterTest, TextColumnsCarryTheirDocumentedCodes) {
  TelemetryRow r;
  r.phase = "cut";
  r.allocation_mode = skyprune::control::AllocationMode::Contact;
  r.saw_state = skyprune::cutting::SawState::Jammed;
  EXPECT_EQ(lastFields(r, false, 3), (std::vector<std::string>{"8", "2", "5"}));
  r.phase = "takeoff";
  r.allocation_mode = skyprune::control::AllocationMode::Free;
  r.saw_state = skyprune::cutting::SawState::Off;
  EXPECT_EQ(lastFields(r, false, 3), (std::vector<std::string>{"0", "0", "0"}));
  // A job's file: the codes before the job's two columns.
  r.phase = "return";
  r.allocation_mode = skyprune::control::AllocationMode::Blend;
  r.saw_state = skyprune::cutting::SawState::Coasting;
  r.mission[0] = 2;
  EXPECT_EQ(lastFields(r, true, 5), (std::vector<std::string>{"10", "1", "6", "2", "0"}));
  EXPECT_EQ(skyprune::sim::phaseCode("no such phase"), -1);
}

TEST(TelemetryWriterTest, EveryMissionPhaseHasACodeSharedAcrossMissions) {
  using skyprune::sim::CutMission;
  using skyprune::sim::JobMission;
  using skyprune::sim::phaseCode;
  std::vector<int> cut_codes;
  for (auto p : {CutMission::Phase::Settle, CutMission::Phase::SpinUp, CutMission::Phase::Advance,
                 CutMission::Phase::Cut, CutMission::Phase::BackOff, CutMission::Phase::Hover}) {
    cut_codes.push_back(phaseCode(CutMission::name(p)));
    EXPECT_GE(cut_codes.back(), 0) << CutMission::name(p);
  }
  EXPECT_EQ(cut_codes, (std::vector<int>{5, 6, 7, 8, 9, 1}));
  std::vector<int> job_codes;
  for (auto p : {JobMission::Phase::Transit, JobMission::Phase::Settle, JobMission::Phase::SpinUp,
                 JobMission::Phase::Advance, JobMission::Phase::Cut, JobMission::Phase::BackOff,
                 JobMission::Phase::Return, JobMission::Phase::Hover}) {
    job_codes.push_back(phaseCode(JobMission::name(p)));
  }
  EXPECT_EQ(job_codes, (std::vector<int>{4, 5, 6, 7, 8, 9, 10, 1}));
}

}  // namespace
