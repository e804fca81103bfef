#include "sim/cut_scene.h"

#include "cutting/branch_section.h"
#include "sim/config_io.h"
#include "sim/robot_geometry.h"
#include "sim/species_table.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <string>
#include <cmath>

namespace skyprune::sim {

CutGeometry cutGeometry(const Scenario& s) {
  CutGeometry g;
  const double lean_rad = s.branch.lean_deg * M_PI / 180.0;
  const Eigen::Vector3d axis(std::sin(lean_rad), 0.0, std::cos(lean_rad));
  g.branch_length_m = s.branch.length_m.value_or(cutting::allometricLength_m(s.branch.diameter_m));
  g.branch_mass_kg = s.branch.mass_kg.value_or(cutting::allometricMass_kg(s.branch.diameter_m));
  g.tip_diameter_m = s.branch.tip_diameter_m.value_or(s.branch.diameter_m / 3.0);
  g.cut_point_W_m = s.branch.base_m + s.branch.cut_height_m * axis;
  const double diameter_at_cut =
      s.branch.diameter_m + (g.tip_diameter_m - s.branch.diameter_m) * s.branch.cut_height_m / g.branch_length_m;
  g.standoff_p_W_m = standoffForCut(s, g.cut_point_W_m, diameter_at_cut);
  return g;
}

Eigen::Vector3d standoffForCut(const Scenario& s, const Eigen::Vector3d& cut, double diameter_at_cut) {
  // Hover so the blade plane passes through the cut point and the rim stands off the bark.
  const Eigen::Vector3d& c = s.robot.saw().blade_centre_m;
  const Eigen::Vector3d rim_dir_B = rimDirection_B(s.robot.saw());
  if (rim_dir_B == Eigen::Vector3d::UnitX()) {
    return {cut.x() - diameter_at_cut / 2.0 - s.mission.standoff_m - s.robot.saw().blade.blade_radius_m - c.x(),
            cut.y() - c.y(), cut.z() - c.z()};
  }
  // A blade whose axis leans along x_B: its rim ahead of the centre is off the centre's height,
  // and that rim point is what comes up to the bark at the cut height.
  const Eigen::Vector3d rim_B_m = c + s.robot.saw().blade.blade_radius_m * rim_dir_B;
  return cut - rim_B_m - (diameter_at_cut / 2.0 + s.mission.standoff_m) * Eigen::Vector3d::UnitX();
}

cutting::CutEngineParams cutEngineParams(const Scenario& s, std::size_t blade) {
  cutting::CutEngineParams p = s.cutting.engine;
  const SawConfig& saw = s.robot.saws.at(blade);
  p.saw = saw.blade;
  p.motor = saw.motor;
  const auto table = loadSpeciesTable(s.cutting.species_file);
  p.species = table.at(s.branch.species);
  p.energy.k_E_Nmm15 = p.species.k_E_Nmm15;
  p.gravity_mps2 = s.physics.gravity_mps2;
  return p;
}

physics::SawBodyParams sawBodyParams(const Scenario& s, std::size_t blade) {
  const SawConfig& saw = s.robot.saws.at(blade);
  physics::SawBodyParams sp;
  sp.centre_B_m = saw.blade_centre_m;
  sp.axis_B = spinAxis_B(saw);
  sp.mass_kg = saw.blade_mass_kg;
  sp.spin_inertia_kgm2 = saw.motor.inertia_kgm2;
  sp.mesh_path = saw.blade_mesh;
  sp.housing_radius_m = saw.blade.flange_radius_m;
  sp.clockwise = saw.spin == RotorSpin::Cw;
  return sp;
}

std::vector<std::unique_ptr<physics::SawBody>> addSaws(physics::World& world, const Scenario& s) {
  std::vector<std::unique_ptr<physics::SawBody>> saws;
  for (std::size_t i = 0; i < s.robot.saws.size(); ++i) {
    saws.push_back(std::make_unique<physics::SawBody>(world, sawBodyParams(s, i)));
    for (std::size_t j = 0; j < i; ++j) saws[i]->body().setIgnoreCollisionCheck(&saws[j]->body(), true);
  }
  return saws;
}

std::vector<TelemetryColumn> bladeColumns(std::size_t n) {
  // Static storage for the names (TelemetryColumn's contract), kMaxSaws blades of four columns.
  static const auto names = [] {
    std::array<std::array<std::string, 4>, kMaxSaws> out;
    for (std::size_t i = 0; i < kMaxSaws; ++i) {
      const std::string b = "blade" + std::to_string(i) + "_";
      out[i] = {b + "speed_radps", b + "cut_depth_m", b + "cutting_force_N", b + "contact"};
    }
    return out;
  }();
  std::vector<TelemetryColumn> columns;
  if (n < 2) return columns;
  for (std::size_t i = 0; i < std::min(n, kMaxSaws); ++i) {
    columns.push_back({names[i][0].c_str(), 6});
    columns.push_back({names[i][1].c_str(), 6});
    columns.push_back({names[i][2].c_str(), 6});
    columns.push_back({names[i][3].c_str(), 0});
  }
  return columns;
}

void fillBladeColumns(const std::vector<std::unique_ptr<cutting::CutEngine>>& engines, TelemetryRow& row,
                      std::size_t first) {
  if (engines.size() < 2) return;
  for (std::size_t i = 0; i < engines.size(); ++i) {
    const cutting::CutStatus& b = engines[i]->status();
    row.mission[first + 4 * i] = b.blade_speed_radps;
    row.mission[first + 4 * i + 1] = b.depth_m;
    row.mission[first + 4 * i + 2] = b.main_force_N;
    row.mission[first + 4 * i + 3] = b.contact ? 1.0 : 0.0;
  }
}

cutting::CutStatus combinedCutStatus(const std::vector<std::unique_ptr<cutting::CutEngine>>& engines) {
  cutting::CutStatus out = engines.front()->status();
  for (std::size_t i = 1; i < engines.size(); ++i) {
    const cutting::CutStatus& b = engines[i]->status();
    out.main_force_N += b.main_force_N;
    out.feed_force_N += b.feed_force_N;
    out.power_W += b.power_W;
    out.peak_main_force_N = std::max(out.peak_main_force_N, b.peak_main_force_N);
    if (b.first_contact_s && (!out.first_contact_s || *b.first_contact_s < *out.first_contact_s)) {
      out.first_contact_s = b.first_contact_s;
    }
    if (b.separation_s && (!out.separation_s || *b.separation_s < *out.separation_s)) {
      out.separation_s = b.separation_s;
      out.separation = b.separation;
    }
    if (b.failure != cutting::CutFailure::None && (out.failure == cutting::CutFailure::None || *b.failure_s < *out.failure_s)) {
      out.failure = b.failure;
      out.failure_s = b.failure_s;
    }
    if (b.min_blade_speed_radps && (!out.min_blade_speed_radps || *b.min_blade_speed_radps < *out.min_blade_speed_radps)) {
      out.min_blade_speed_radps = b.min_blade_speed_radps;
    }
  }
  return out;
}

unsigned contactMask(const std::vector<std::unique_ptr<cutting::CutEngine>>& engines) {
  unsigned mask = 0;
  for (std::size_t i = 0; i < engines.size(); ++i) {
    if (engines[i]->status().contact) mask |= 1u << i;
  }
  return mask;
}

void shareSeparation(const std::vector<std::unique_ptr<cutting::CutEngine>>& engines, double t_s) {
  if (engines.size() < 2) return;
  for (const auto& e : engines) {
    if (!e->status().separated()) continue;
    for (const auto& other : engines) other->branchSeparatedBy(t_s, e->status().separation);
    return;
  }
}

void setWoodParams(physics::TreeParams& tp, const Scenario& s, const cutting::CutEngineParams& ep) {
  tp.friction = ep.species.friction_static;
  tp.moe_Pa = ep.species.moe_Pa;
  tp.bending = s.physics.branch_bending;
  tp.segments = s.physics.branch_segments;
  tp.damping_ratio = s.physics.branch_damping_ratio;
  tp.wind = {s.disturbance.wind.velocity_mps, s.disturbance.wind.gust_amplitude_mps,
             s.disturbance.wind.gust_frequency_hz};
  tp.has_wind = !tp.wind.mean_W_mps.isZero() || !tp.wind.gust_amplitude_W_mps.isZero();
}

CutScene buildCutScene(physics::World& world, const Scenario& s, const std::filesystem::path& mesh_dir) {
  CutScene scene;
  scene.geometry = cutGeometry(s);
  scene.saws = addSaws(world, s);

  physics::TreeParams tp;
  tp.base_W_m = s.branch.base_m;
  tp.branch_diameter_m = s.branch.diameter_m;
  tp.branch_tip_diameter_m = scene.geometry.tip_diameter_m;
  tp.branch_length_m = scene.geometry.branch_length_m;
  tp.branch_mass_kg = scene.geometry.branch_mass_kg;
  tp.lean_rad = s.branch.lean_deg * M_PI / 180.0;
  tp.mesh_dir = mesh_dir.string();
  tp.branch_mesh_path = s.branch.mesh;
  tp.joint_at_m = s.branch.cut_height_m;  // the joint that carries the cut section's moment
  setWoodParams(tp, s, cutEngineParams(s));
  scene.tree = std::make_unique<physics::Tree>(world, tp);
  for (std::size_t i = 0; i < scene.saws.size(); ++i) {
    scene.engines.push_back(std::make_unique<cutting::CutEngine>(world, *scene.saws[i], *scene.tree, cutEngineParams(s, i)));
  }
  return scene;
}

}  // namespace skyprune::sim
