#pragma once
// What is measured on a state: stresses (Love–Weber, tension positive), the paper's p, q, q_N,
// q_T, coordination with and without rattlers, fabric, unbalanced force ratio.
#include <cstdint>
#include <vector>

#include "libdem/core/state.hpp"

namespace dem {

struct Observables {
  std::int64_t step = 0;
  double time = 0;
  Mat3 stress = Mat3::Zero();             // sigma = -(1/V) sum sym(F (x) l), Pa, tension positive
  Mat3 stress_normal = Mat3::Zero();      // the part carried by normal forces
  Mat3 stress_tangential = Mat3::Zero();  // the part carried by tangential forces
  double pressure = 0;                    // p = -tr(sigma)/3
  double q = 0, q_normal = 0, q_tangential = 0;  // q = -(sigma33 - (sigma11+sigma22)/2)/2
  Mat3 strain = Mat3::Zero();             // from the reference state, tension positive
  double volume_strain = 0;               // Phi = -tr(strain)
  double shear_strain = 0;                // gamma = -(eps33 - (eps11+eps22)/2)/2
  double solid_fraction = 0;
  std::int64_t n_contacts = 0;            // touching pairs (overlap > 0)
  std::int64_t n_rattlers = 0;            // too few contacts (rattler_min_contacts), removed iteratively
  double coordination = 0;                // 2 Nc / N
  double coordination_no_rattlers = 0;    // 2 Nc' / (N - rattlers)
  double sliding_fraction = 0;            // sliding contacts / contacts
  Mat3 fabric = Mat3::Zero();             // <n (x) n> over contacts
  double unbalanced_force_ratio = 0;      // mean |net force| / mean |contact force|
  double kinetic_energy = 0;              // J, translational + rotational (fluctuations)
  double elastic_energy = 0;              // J, Hertz normal springs: sum (2/5) f_N delta
  double inertial_number = 0;             // I = max_a |D_aa| <d> sqrt(rho / p) of the cell's drive
};

// A state along the triaxial path where the incremental response is measured.
struct StarPoint {
  std::int64_t index = 0;
  double gamma = 0;            // shear strain from the isotropic state
  double gamma_over_phi0 = 0;  // gamma / Phi0, Phi0 as given in the scene
  double pressure = 0, q = 0;  // Pa
  double volume_strain = 0;    // Phi from the isotropic state
  double phi0 = 0;             // the scene's Phi0
  double phi0_overlaps = 0;    // the packing's own Phi0, 3 <delta> / <d> over contacts (affine estimate)
};

// The volume strain an affine isotropic compression needs to make the packing's overlaps,
// 3 <delta> / <d> over the touching pairs: the packing's own estimate of the paper's Phi0.
double overlap_volume_strain(const State& state);

Observables measure(const State& state);

// Rattler flags: a particle with fewer than `min_contacts` force-carrying contacts, removing
// rattlers iteratively (their contacts no longer count for their neighbours).
std::vector<std::uint8_t> find_rattlers(const State& state, int min_contacts = 4);

// The contacts a particle needs to be held: 4 without friction (3 compressive forces on a
// sphere are coplanar and leave it free); 2 with friction, where two or three contacts can hold
// a sphere, and where the 4-contact rule, applied iteratively to a sheared packing (k ~ 5),
// removes every particle.
int rattler_min_contacts(const State& state);

}  // namespace dem
