#pragma once
// What each theoretical estimate of A reports: the tensor, the time it took, and where its loss
// of major symmetry comes from (the affine part, from the contact tangents alone, and the
// fluctuation part, from the particles' non-affine motion), the estimator's own asymmetry with
// every contact elastic (its floor), and for sliding loading whether the contacts assumed sliding
// would keep sliding.
#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "libstiff/tensor/transverse_isotropy.hpp"

namespace stiff {

struct SymmetryDiagnostics {
  double defect = 0;              // ||A - A^T|| / ||A|| (major symmetry, tensor.hpp)
  double affine_defect = 0;       // the same of the affine part A^V, relative to ||A||
  double fluctuation_defect = 0;  // the same of A - A^V, relative to ||A||
  // The estimator's defect with every contact sticking, same network and prestress terms; NaN
  // when not computed (the estimate is itself the elastic one, or no floor was asked for).
  double floor = std::numeric_limits<double>::quiet_NaN();
  TransverseIsotropy ti;          // closest TI tensor without major symmetry (six constants)
};

// Contacts assumed sliding whose plastic multiplier comes out negative (they would stick), per
// strain column in the sense SolveOptions::column_sign gives it.
struct Admissibility {
  std::size_t n_sliding = 0;
  std::array<std::size_t, 6> n_stop_sliding{};
  double inadmissible_fraction = 0;  // sum over columns / (6 n_sliding); 0 without sliding contacts
};

struct TheoryEstimate {
  std::string name;                    // "affine", "pair", "statistical", "closed_form"
  Matrix6 A = Matrix6::Zero();         // components A_(ij)(kl), Pa (tensor.hpp)
  Matrix6 A_affine = Matrix6::Zero();  // its affine part (q = 0) with the same contact tangents
  double seconds = 0;                  // wall clock of the estimate (the floor's solve excluded)
  SymmetryDiagnostics symmetry;
  Admissibility admissibility;
  std::size_t n_pairs = 0;             // pair problems solved
  std::size_t n_pseudo_inverse = 0;    // of those, singular ones solved by the pseudo-inverse
};

// From per-contact masks of the strain columns (bit m) in which a sliding contact would stick.
Admissibility admissibility_of(const std::vector<unsigned>& stop_sliding_columns, std::size_t n_sliding);

// defect, affine_defect, fluctuation_defect and ti of A with affine part A_affine (floor untouched).
SymmetryDiagnostics symmetry_diagnostics(const Matrix6& A, const Matrix6& A_affine);

// What every estimate ends with once its A and A_affine are summed: the admissibility of its sliding
// contacts, its symmetry diagnostics and the seconds since it started.
void finish_estimate(TheoryEstimate& est, const std::vector<unsigned>& stop_sliding_columns, std::size_t n_sliding,
                     double seconds);

}  // namespace stiff
