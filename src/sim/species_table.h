// The wood species table (assets/wood_species.yaml): read with the same validation as scenarios.
#pragma once

#include "cutting/species.h"
#include "sim/config.h"

#include <filesystem>
#include <map>
#include <string>

namespace skyprune::sim {

struct SpeciesEntry {
  double density_kgpm3 = 900.0;
  double mor_Pa = 40e6;
  double moe_Pa = 8e9;
  double k_E_Nmm15 = 33.0;
  double friction_static = 0.6;
  double friction_kinetic = 0.3;
  template <class V> void fields(V& v) {
    v.field("density_kgpm3", density_kgpm3, Range::positive());
    v.field("mor_Pa", mor_Pa, {1e5, 1e9, false});
    v.field("moe_Pa", moe_Pa, {1e7, 1e12, false});
    v.field("k_E_Nmm15", k_E_Nmm15, Range::positive());
    v.field("friction_static", friction_static, Range::closed(0.0, 2.0));
    v.field("friction_kinetic", friction_kinetic, Range::closed(0.0, 2.0));
  }
};

/// name -> species. Throws ConfigError naming the file, line and key.
std::map<std::string, cutting::WoodSpecies> loadSpeciesTable(const std::filesystem::path& path);

}  // namespace skyprune::sim
