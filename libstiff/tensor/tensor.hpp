#pragma once
// The incremental stiffness tensor A_ijkl (d sigma_ij = A_ijkl d eps_kl) and what is measured
// on it. A is held as its 6x6 array of components A_(ij)(kl) in Voigt order 11,22,33,23,13,12
// with no weights (voigt.hpp); it has the minor symmetries by construction (symmetric stress,
// symmetric strain) but not necessarily the major one.
#include <array>

#include "libstiff/assembly/assembly.hpp"

namespace stiff {

using Tensor4 = std::array<double, 81>;  // [i][j][k][l], row-major

inline int tensor_index(int i, int j, int k, int l) { return ((i * 3 + j) * 3 + k) * 3 + l; }

Tensor4 to_tensor(const Matrix6& components);
Matrix6 to_components(const Tensor4& A);  // reads A_(ij)(kl) with i<=j, k<=l

// Mandel form: sqrt(2) on the shear rows and columns, so that the Frobenius norm of the 6x6
// equals that of the 81 components and the matrix is symmetric exactly when A has major symmetry.
Matrix6 to_mandel(const Matrix6& components);

double frobenius_norm(const Matrix6& components);  // of the 81 components
// ||A_ijkl - A_klij|| / ||A||
double major_symmetry_defect(const Matrix6& components);

// A'_ijkl = Q_ia Q_jb Q_kc Q_ld A_abcd
Matrix6 rotate(const Matrix6& components, const Mat3& Q);

// Isotropic parts: bulk B = A_iijj / 9, shear G = (A_ijij - A_iijj / 3) / 10 (exact for an
// isotropic A; the moduli of its isotropic projection otherwise).
double bulk_modulus(const Matrix6& components);
double shear_modulus(const Matrix6& components);

// Reuss bound of the bulk modulus from the energy principle (docs/stiffness.md):
// B_R = V p^2 / sum_c (f_N^2 / K_N + |f_T|^2 / K_T), over the given contacts.
double reuss_bulk_bound(const ContactNetwork& network, const std::vector<std::uint8_t>& active_contact);

}  // namespace stiff
