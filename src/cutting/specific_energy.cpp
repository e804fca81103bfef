#include "cutting/specific_energy.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/config_check.h"

namespace skyprune::cutting {

namespace {
constexpr double kMmPerM = 1e3;
constexpr double kJpm3PerNpmm2 = 1e6;  // 1 N/mm^2 = 1e6 J/m^3
}  // namespace

void SpecificEnergyConfig::validate() const {
  using detail::require;
  require(constant_Jpm3 > 0.0 && std::isfinite(constant_Jpm3), "specific_energy.constant_Jpm3",
          constant_Jpm3, "> 0 (J/m^3; 0.2 J/mm^3 = 2e8)");
  require(k_E_Nmm15 > 0.0 && std::isfinite(k_E_Nmm15), "specific_energy.k_E_Nmm15", k_E_Nmm15,
          "> 0 (N/mm^1.5)");
  require(c_green > 0.0 && std::isfinite(c_green), "specific_energy.c_green", c_green, "> 0");
  require(chip_floor_m > 0.0 && std::isfinite(chip_floor_m), "specific_energy.chip_floor_m",
          chip_floor_m, "> 0 (m)");
  require(cap_Jpm3 > 0.0 && std::isfinite(cap_Jpm3), "specific_energy.cap_Jpm3", cap_Jpm3,
          "> 0 (J/m^3; 0.5 J/mm^3 = 5e8)");
}

double chipThickness_m(double feed_mps, int teeth, double blade_speed_radps) {
  assert(teeth >= 1);
  if (!(feed_mps > 0.0)) return 0.0;
  if (!(blade_speed_radps > 0.0)) return std::numeric_limits<double>::infinity();
  const double rev_per_s = blade_speed_radps / (2.0 * std::numbers::pi);
  return feed_mps / (static_cast<double>(teeth) * rev_per_s);
}

double specificEnergy_Jpm3(const SpecificEnergyConfig& config, double chip_thickness_m) {
  if (config.model == SpecificEnergyConfig::Model::Constant) return config.constant_Jpm3;
  const double h_mm = std::max(chip_thickness_m, config.chip_floor_m) * kMmPerM;
  const double k_Npmm2 = config.c_green * config.k_E_Nmm15 / std::sqrt(h_mm);
  return std::min(k_Npmm2 * kJpm3PerNpmm2, config.cap_Jpm3);
}

}  // namespace skyprune::cutting
