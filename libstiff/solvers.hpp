#pragma once
// Sparse direct solves of K X = B with several right-hand sides on one factorisation.
// CHOLMOD (symmetric positive definite), UMFPACK (general), and Eigen's SimplicialLDLT /
// SparseLU as an independent cross-check. Every solve reports what it cost and how good it is.
#include <Eigen/Dense>
#include <string>

#include "libstiff/assembly.hpp"

namespace stiff {

enum class Backend { automatic, cholmod, umfpack, eigen };
Backend parse_backend(const std::string& name);  // throws std::invalid_argument naming the value
std::string to_string(Backend b);

struct SolverReport {
  std::string backend;     // "cholmod", "umfpack", "eigen"
  std::string method;      // e.g. "supernodal LL^T", "LU (unsymmetric strategy)"
  std::string ordering;    // fill-reducing ordering the backend chose
  double rcond = std::nan("");  // the backend's reciprocal condition estimate (NaN if none)
  double residual = std::nan("");  // max over columns ||K x - b||_inf / (||K||_inf ||x||_inf + ||b||_inf)
  bool failed = false;     // factorisation refused: not positive definite or exactly singular
  std::string problem;     // why, when failed
  double analyse_seconds = 0, factorise_seconds = 0, solve_seconds = 0;
  double factor_nonzeros = 0;
  double flops = 0;        // factorisation flop count where the backend reports it
};

struct Solution {
  Eigen::MatrixXd x;
  SolverReport report;
};

// `symmetric` says K equals its transpose (CHOLMOD and Eigen's LDL^T read its upper triangle).
// Backend::automatic is CHOLMOD when symmetric, UMFPACK otherwise. Asking CHOLMOD for a
// non-symmetric K throws std::invalid_argument.
Solution solve(const SparseMatrix& K, const Eigen::MatrixXd& B, Backend backend, bool symmetric);

// Normwise backward error of each column, the largest (see SolverReport::residual).
double backward_error(const SparseMatrix& K, const Eigen::MatrixXd& x, const Eigen::MatrixXd& B);

}  // namespace stiff
