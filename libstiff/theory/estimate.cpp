#include "libstiff/theory/estimate.hpp"

namespace stiff {

namespace {
// ||X - X^T|| of the 81 components, from tensor.hpp's relative defect.
double absolute_defect(const Matrix6& X) {
  const double norm = frobenius_norm(X);
  return norm > 0 ? major_symmetry_defect(X) * norm : 0.0;
}
}  // namespace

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

}  // namespace stiff
