// Wood species properties, SI (docs/model.md §9). Values are data: the scenario loader reads them from
// a species file and converts there (e.g. MOR given in MPa becomes Pa once, at load).
// Typical green values: density ~900 kg/m^3; MOR pine 40, poplar 37, willow 33, camphor 42,
// eucalyptus 55 MPa; MOE 5-12 GPa; k_E ~22 N/mm^1.5 softwood, ~33 hardwood; steel on green wood
// friction static 0.6, kinetic 0.3.
#pragma once

#include <string>

namespace skyprune::cutting {

struct WoodSpecies {
  std::string name;
  double density_kgpm3;     // fresh (green) density, kg/m^3
  double mor_Pa;            // modulus of rupture, green, Pa
  double moe_Pa;            // modulus of elasticity in bending, green, Pa
  double k_E_Nmm15;         // size-effect specific-energy coefficient, N/mm^1.5 (specific_energy.h)
  double friction_static;   // steel on green wood, static
  double friction_kinetic;  // steel on green wood, sliding
};

}  // namespace skyprune::cutting
