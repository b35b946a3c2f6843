// Eigen's own sparse factorisations: an independent cross-check of the other backends.
#include <cmath>
#include <string>
#include <type_traits>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include "libstiff/linear/direct_backends.hpp"
#include "libstiff/solve/stopwatch.hpp"

namespace stiff {

namespace {

template <class Factorisation>
Solution solve_eigen(const SparseMatrix& K, const Eigen::MatrixXd& B, const char* method) {
  Solution out;
  out.report.backend = "eigen";
  out.report.method = method;
  Factorisation f;
  auto t0 = Clock::now();
  f.analyzePattern(K);
  out.report.analyse_seconds = seconds_since(t0);
  t0 = Clock::now();
  f.factorize(K);
  out.report.factorise_seconds = seconds_since(t0);
  if (f.info() != Eigen::Success) {
    out.report.failed = true;
    out.report.problem = std::string("K is singular (Eigen ") + method + " failed)";
    out.x = Eigen::MatrixXd::Constant(B.rows(), B.cols(), std::nan(""));
    return out;
  }
  t0 = Clock::now();
  out.x = f.solve(B);
  out.report.solve_seconds = seconds_since(t0);
  if constexpr (std::is_same_v<Factorisation, Eigen::SimplicialLDLT<SparseMatrix, Eigen::Upper>>) {
    const Eigen::VectorXd d = f.vectorD().cwiseAbs();
    out.report.rcond = d.size() ? d.minCoeff() / d.maxCoeff() : 1.0;  // pivot ratio, as CHOLMOD's
    out.report.ordering = "AMD";
    if (f.vectorD().minCoeff() <= 0.0) {
      out.report.failed = true;
      out.report.problem = "K is not positive definite (Eigen LDL^T has a non-positive pivot)";
    }
  } else {
    out.report.ordering = "COLAMD";
  }
  return out;
}

}  // namespace

Solution solve_eigen(const SparseMatrix& K, const Eigen::MatrixXd& B, bool symmetric) {
  return symmetric ? solve_eigen<Eigen::SimplicialLDLT<SparseMatrix, Eigen::Upper>>(K, B, "simplicial LDL^T")
                   : solve_eigen<Eigen::SparseLU<SparseMatrix, Eigen::COLAMDOrdering<int>>>(K, B, "supernodal LU");
}

}  // namespace stiff
