#pragma once
// Global stiffness K = -dR/dq, strain load L = -dR/d(epsilon) and stress sensitivities of a
// contact network, assembled from the exact contact Jacobians (contact_jacobian.hpp).
// Equilibrium of the increment: K q = -L epsilon; stress increment d sigma = S_E epsilon + S_q q.
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <vector>

#include "libstiff/assembly/contact_jacobian.hpp"
#include "libstiff/assembly/dofs.hpp"
#include "libstiff/network/network.hpp"

namespace stiff {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using StressRows = Eigen::Matrix<double, 6, Eigen::Dynamic>;

struct AssemblyOptions {
  bool geometric = true;                    // prestress terms (docs/stiffness.md; --geometric)
  std::vector<ContactState> contact_state;  // per contact; empty = all sticking
  std::vector<std::uint8_t> contact_active; // per contact; empty = all
};

struct Assembly {
  SparseMatrix K;        // dof x dof
  Eigen::MatrixXd load;  // dof x 6: L, column m for the unit strain E^(m) (voigt.hpp)
  StressRows stress_dofs;  // 6 x dof: d sigma / d q, rows in Voigt order
  Matrix6 stress_strain;   // d sigma / d epsilon at q = 0: the affine (Voigt) tensor
  double asymmetry = 0;    // max |K - K^T| / max |K|
  bool symmetric = false;  // K equal to its transpose to round-off (asymmetry <= 1e-13)
};

Assembly assemble(const ContactNetwork& network, const DofMap& dofs, const AssemblyOptions& options);

// max |K - K^T| / max |K|
double asymmetry(const SparseMatrix& K);

}  // namespace stiff
