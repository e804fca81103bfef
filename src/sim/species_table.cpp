#include "sim/species_table.h"

#include "sim/config_io.h"

namespace skyprune::sim {

std::map<std::string, cutting::WoodSpecies> loadSpeciesTable(const std::filesystem::path& path) {
  const YAML::Node root = loadYamlFile(path);
  Origin origin{path.string(), path.parent_path(), true};
  if (!root.IsMap() || !root["species"] || !root["species"].IsMap()) {
    throw ConfigError(path.string() + ": expected a mapping 'species:' of name -> properties");
  }
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (it->first.Scalar() != "species") {
      throw ConfigError(path.string() + ":" + std::to_string(it->first.Mark().line + 1) + ": unknown key '" +
                        it->first.Scalar() + "' (expected species)");
    }
  }
  std::map<std::string, cutting::WoodSpecies> table;
  for (auto it = root["species"].begin(); it != root["species"].end(); ++it) {
    const std::string name = it->first.Scalar();
    if (!it->second.IsMap()) {
      throw ConfigError(path.string() + ":" + std::to_string(it->second.Mark().line + 1) + ": key 'species." + name +
                        "': expected a mapping of properties");
    }
    SpeciesEntry e;
    FieldReader r(it->second, "species." + name, origin);
    e.fields(r);
    r.finish();
    table[name] = {name, e.density_kgpm3, e.mor_Pa, e.moe_Pa, e.k_E_Nmm15, e.friction_static, e.friction_kinetic};
  }
  return table;
}

}  // namespace skyprune::sim
