#pragma once
// The direct backends' whole solves, for the dispatch in backend.cpp (each lives in its own file).
#include <memory>

#include "libstiff/linear/solvers.hpp"

namespace stiff {

// CHOLMOD, supernodal LL^T (cholmod_factor.cpp). `keep` receives the factors when they exist.
Solution solve_cholmod(const SparseMatrix& K, const Eigen::MatrixXd& B, std::shared_ptr<const Factor>* keep);

// Eigen's SimplicialLDLT (symmetric, upper triangle) or SparseLU (eigen_factor.cpp): the cross-check
// that shares no code with the other backends.
Solution solve_eigen(const SparseMatrix& K, const Eigen::MatrixXd& B, bool symmetric);

}  // namespace stiff
