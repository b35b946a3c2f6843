#pragma once
// The isotropic mean-field pair theory in closed form. A particle's other contacts enter its pair
// problem only through their fabric moments about the partner direction m,
//   <Sigma1> = -a1 m,  <Sigma2> = b0 I + b1 m m,
//   <Sigma3>_ijk = c0 m_i m_j m_k + c1 (m_i d_jk + m_j d_ik + m_k d_ij),  m0 = 3 b0 + b1,
// (uniform springs K_N, K_T, branch 2R, lever R). The symmetric pair solution then corrects each
// contact's relative displacement by three scalars g_n, g_v, f_t, and the moduli follow.
#include "libstiff/theory/estimate.hpp"
#include "libstiff/theory/mean_field.hpp"
#include "libstiff/theory/pair_system.hpp"

namespace stiff {

struct FabricMoments {
  double m0 = 0, a1 = 0, b0 = 0, b1 = 0, c0 = 0, c1 = 0;
};

// Closures for coordination number k. Balanced: each particle's own fabric isotropic with no odd
// moments (the affine field balances: Walton/Digby). Independent: the other neighbours ignore the
// partner. Cap60: the other neighbours uniform outside the 60 degree cap around the partner.
FabricMoments balanced_closure(double k);
FabricMoments independent_closure(double k);
FabricMoments cap60_closure(double k);

// The environment these moments give a particle seen along partner direction m.
Environment environment_of_moments(const FabricMoments& moments, const Vec3& m, double K_N, double K_T, double R);

struct ClosedForm {
  double g_n = 0, g_v = 0, f_t = 0;  // Delta_n = 2R (g_n e_n + g_v tr eps), Delta_t = 2R f_t P eps n
  double bulk = 0, shear = 0;        // K and mu of the isotropic tensor
  Matrix6 A = Matrix6::Zero();
};
// C0 = (contacts per volume) (2R)^2; Walton/Digby is g_n = f_t = 1, g_v = 0.
ClosedForm closed_form(const FabricMoments& moments, double K_N, double K_T, double C0);

// The moments measured on a network: averages over every incidence (particle, contact) of its other
// contacts' outward normals about the contact's direction; springs weighted by l^2, C0 = sum l^2 / V.
struct MeasuredFabric {
  FabricMoments moments;
  double coordination = 0;  // 2 contacts / particles, active ones
  double K_N = 0, K_T = 0, C0 = 0;
};
MeasuredFabric measure_fabric(const PairSystem& system);

// The closed form with the network's measured moments and mean elastic springs (sliding ignored: an
// isotropic, elastic reading); A_affine is its Walton/Digby value.
struct ClosedFormEstimate {
  TheoryEstimate estimate;
  MeasuredFabric fabric;
  ClosedForm closed;
};
ClosedFormEstimate closed_form_estimate(const PairSystem& system);

// The published frictionless closed form of Jenkins, Johnson, La Ragione & Makse (2005), in the
// transcription docs/theory.md gives (with its fitted decimal coefficients, unverified against the
// paper): mu / mu_aff, lambda / lambda_aff (mu_aff = lambda_aff = phi k K_N / (10 pi R)) and
// K / K_aff against coordination number k; psi = k / 3. Meaningful near k = 6 only (mu < 0 for
// k <= 5). first_order: its 1/psi term alone. For cross-checks of order of magnitude.
struct PublishedFrictionless {
  double shear = 0, lame = 0, bulk = 0;
};
PublishedFrictionless jenkins2005_frictionless(double k, bool first_order = false);

}  // namespace stiff
