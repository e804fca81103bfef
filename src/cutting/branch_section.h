// Branch geometry and strength for the break-before-through criterion (docs/model.md §9).
//
// A cut of depth d from one side of a round branch (diameter D = 2R) leaves a circular segment as
// the ligament. With cos(alpha) = (d - R) / R (alpha = half-angle of the segment's arc, pi uncut,
// 0 through), about the axis through the circle's centre parallel to the cut face:
//   A   = R^2 (alpha - sin a cos a)
//   y   = 2 R sin^3 a / (3 (alpha - sin a cos a))          centroid, from the centre, away from the cut
//   I_o = R^4 / 4 (alpha - sin a cos a + 2 sin^3 a cos a)
//   I_c = I_o - A y^2                                     about the ligament's own centroidal axis
// (the standard circular-segment section properties, as tabulated for plane areas in Roark).
// The branch breaks when M c_max / I_c >= k_n MOR, M the bending moment at the cut.
#pragma once

namespace skyprune::cutting {

struct LigamentSection {
  double area_m2;             // A
  double centroid_offset_m;   // y: centroid from the branch's centre, towards the uncut side
  double inertia_m4;          // I_c, about the centroidal axis parallel to the cut face
  double extreme_fibre_m;     // c_max: larger distance from that axis to the ligament's edge
  double section_modulus_m3;  // S = I_c / c_max (0 once cut through)
};

// Ligament after a cut of depth d (clamped to [0, D]) in a branch of diameter D > 0.
// d = 0 gives the full disc (S = pi D^3 / 32); d = D gives all zeros. For a thin remaining segment
// (alpha < 0.3) the difference I_o - A y^2 loses its digits to cancellation, so there a power series
// in alpha is used instead (matched to the closed form to ~1e-12 relative at the switch).
LigamentSection ligamentSection(double diameter_m, double depth_m);

// Extreme-fibre bending stress M c_max / I_c, Pa (M in N m, >= 0). +infinity for a cut-through
// section under a moment, 0 with no moment.
double bendingStress_Pa(double moment_Nm, const LigamentSection& section);

// Allometry of fresh hardwood branches for scenario generation, fitted to 21 measured branches
// (docs/model.md §9); the fit is in D in centimetres.
struct BranchAllometry {
  double length_coeff_m = 1.02;  // L[m] = length_coeff * D[cm]^length_exponent
  double length_exponent = 0.78;
  double mass_coeff_kg = 0.043;  // m[kg] = mass_coeff * D[cm]^mass_exponent (laterals included)
  double mass_exponent = 2.79;
  double com_fraction = 0.35;    // CoM distance from the base as a fraction of L, (0, 1)
  void validate() const;         // throws std::invalid_argument naming the key ("allometry.*")
};

double allometricLength_m(double diameter_m, const BranchAllometry& fit = {});
double allometricMass_kg(double diameter_m, const BranchAllometry& fit = {});
double allometricComDistance_m(double diameter_m, const BranchAllometry& fit = {});  // 0.35 L

// Bending moment of a branch's own weight about the cut at its base: M = m g x_cg cos(beta), N m,
// with beta the branch's elevation above the horizontal (0: horizontal, worst case) and g in m/s^2.
double rootMoment_Nm(double mass_kg, double com_distance_m, double elevation_rad, double g_mps2);

// Smallest cut depth (m) at which the ligament breaks, M c_max / I_c >= k_n MOR, found by bisection
// to 1e-9 D (the stress rises monotonically with depth). 0 if the uncut branch already fails;
// D if it never does (moment <= 0). Preconditions: D > 0, MOR > 0, k_n > 0.
double snapDepth_m(double diameter_m, double moment_Nm, double mor_Pa, double k_n = 0.8);

}  // namespace skyprune::cutting
