// Specific cutting energy K of green wood, J/m^3 (docs/model.md §8).
//
// Units trap: the wood-cutting literature quotes K in N/mm^2, and
//   1 N/mm^2 = 1 J/cm^3 = 0.001 J/mm^3 = 1e6 J/m^3,
// and the size-effect law below is a fit with h in mm and k_E in N/mm^1.5, giving N/mm^2. Everything
// outside this file is SI (J/m^3); the conversion happens once, in specificEnergy_Jpm3().
//
// Size effect (Ettelt's law, in the form docs/model.md §8 gives): thin chips cost more energy per unit
// volume, K(h) = C_green k_E / sqrt(h), with C_green the correction from dry to green wood.
// At drone chip loads (h ~ 12 um) hardwood gives K ~ 0.25 J/mm^3; sawmill chips (0.1 mm) ~ 0.09.
#pragma once

#include "common/config_fields.h"

namespace skyprune::cutting {

struct SpecificEnergyConfig {
  enum class Model { Constant, SizeEffect };
  /// How the scenario names the models (`cutting.specific_energy`).
  static constexpr EnumNames<Model, 2> kModelNames{{{"constant", Model::Constant}, {"size_effect", Model::SizeEffect}}};
  Model model = Model::Constant;
  /// K of the Constant model, J/m^3 (0.30 J/mm^3: the size-effect law for hardwood, k_E 33 and
  /// C_green 0.85, at the default saw's chip at full speed and 3 cm/s, h = 8.4 um; docs/model.md 8).
  double constant_Jpm3 = 0.30e9;
  double k_E_Nmm15 = 33.0;       // Ettelt coefficient, N/mm^1.5: ~22 softwood, ~33 hardwood, > 0
  double c_green = 0.85;         // green-wood factor, > 0
  double chip_floor_m = 5e-6;    // chips thinner than this are evaluated at it (5 um), m, > 0
  double cap_Jpm3 = 0.5e9;       // upper bound on K (0.5 J/mm^3), J/m^3, > 0
  /// Scenario keys `cutting.*` (k_E comes from the branch's species).
  template <class V> void fields(V& v) {
    v.choice("specific_energy", model, kModelNames);
    v.scaled("constant_K_Jpmm3", constant_Jpm3, 1e9, Range{0.0, 1.0, true});
    v.field("c_green", c_green, Range::positive());
  }
  void validate() const;         // throws std::invalid_argument naming the key ("specific_energy.*")
};

// Mean chip thickness h = u / (z n), metres, with n = omega / (2 pi) the blade's rev/s: the feed per
// tooth, which for a blade crossing the branch at right angles to the feed is also the chip's
// thickness (docs/model.md §8). u = feed speed (m/s, a negative feed is treated as 0), z = teeth (>= 1),
// omega = blade speed (rad/s). A stopped blade under feed gives +infinity; no feed gives 0.
double chipThickness_m(double feed_mps, int teeth, double blade_speed_radps);

// K at chip thickness h (metres), J/m^3. Constant: config.constant_Jpm3. SizeEffect:
// C_green k_E / sqrt(max(h, chip_floor) in mm) N/mm^2, times 1e6, at most cap_Jpm3.
// h = +infinity gives 0 (SizeEffect).
double specificEnergy_Jpm3(const SpecificEnergyConfig& config, double chip_thickness_m);

}  // namespace skyprune::cutting
