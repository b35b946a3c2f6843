#pragma once
// The closest transversely isotropic tensor about axis 3 (docs/design.md "Conventions"): five
// constants A1111 (= A2222), A3333, A1122, A1133 (= A2233 = A3311 = A3322), A2323 (= A1313),
// with A1212 = (A1111 - A1122)/2 — or six when major symmetry is not imposed, A3311 (= A3322)
// apart from A1133. "Closest" in the Frobenius norm of the 81 components: an orthogonal
// projection onto the span of the constants' basis tensors.
#include "libstiff/tensor/tensor.hpp"

namespace stiff {

struct TransverseIsotropy {
  bool major_symmetric = true;  // 5 constants (A3311 = A1133) or 6
  double A1111 = 0, A3333 = 0, A1122 = 0, A1133 = 0, A3311 = 0, A2323 = 0, A1212 = 0;
  double distance = 0;  // ||A - A_TI|| / ||A||
  Matrix6 closest = Matrix6::Zero();
};

TransverseIsotropy closest_transversely_isotropic(const Matrix6& components, bool major_symmetric);

// Engineering constants of a stiffness (inverted with engineering shear strains): Young's
// moduli E_h (axis 1) and E_v (axis 3), Poisson ratios nu_hh = -eps2/eps1 and nu_hv = -eps3/eps1
// under sigma11, nu_vh = -eps1/eps3 under sigma33, shear moduli G_vh (23) and G_hh (12).
struct EngineeringConstants {
  double E_h = 0, E_v = 0, nu_hh = 0, nu_hv = 0, nu_vh = 0, G_vh = 0, G_hh = 0;
};
EngineeringConstants engineering_constants(const Matrix6& components);

}  // namespace stiff
