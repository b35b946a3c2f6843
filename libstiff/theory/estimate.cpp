#include "libstiff/theory/estimate.hpp"

namespace stiff {

namespace {
// ||X - X^T|| of the 81 components, from tensor.hpp's relative defect.
double absolute_defect(const Matrix6& X) {
  const double norm = frobenius_norm(X);
  return norm > 0 ? major_symmetry_defect(X) * norm : 0.0;
}
}  // namespace

Admissibility admissibility_of(const std::vector<unsigned>& stop, std::size_t n_sliding) {
  Admissibility adm;
  adm.n_sliding = n_sliding;
  std::size_t total = 0;
  for (unsigned mask : stop)
    for (int m = 0; m < 6; ++m)
      if (mask >> m & 1u) ++adm.n_stop_sliding[m], ++total;
  adm.inadmissible_fraction = n_sliding ? static_cast<double>(total) / (6.0 * static_cast<double>(n_sliding)) : 0.0;
  return adm;
}

SymmetryDiagnostics symmetry_diagnostics(const Matrix6& A, const Matrix6& A_affine) {
  SymmetryDiagnostics d;
  const double norm = frobenius_norm(A);
  d.defect = major_symmetry_defect(A);
  if (norm > 0) {
    d.affine_defect = absolute_defect(A_affine) / norm;
    d.fluctuation_defect = absolute_defect(A - A_affine) / norm;
  }
  d.ti = closest_transversely_isotropic(A, false);
  return d;
}

void finish_estimate(TheoryEstimate& est, const std::vector<unsigned>& stop, std::size_t n_sliding, double seconds) {
  est.admissibility = admissibility_of(stop, n_sliding);
  est.symmetry = symmetry_diagnostics(est.A, est.A_affine);
  est.seconds = seconds;
}

}  // namespace stiff
