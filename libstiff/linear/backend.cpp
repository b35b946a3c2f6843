// The backends' names and the choice among them: which one solves K X = B, and the check every
// solve gets (its backward error), whichever backend made it.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "libstiff/linear/direct_backends.hpp"
#include "libstiff/linear/solvers.hpp"
#include "libstiff/solve/stopwatch.hpp"

namespace stiff {

namespace {

// Backward error above which a column solved without refinement is refined.
constexpr double refine_above = 1e-13;

// The LU backends (UMFPACK, MUMPS): all columns in one solve, then iterative refinement of the
// columns that need it, one at a time (refinement costs about three solves, and MUMPS refines a
// single right-hand side).
template <class LU>
Solution solve_lu(const SparseMatrix& K, const Eigen::MatrixXd& B, std::shared_ptr<const Factor>* keep) {
  Solution out;
  auto lu = std::make_shared<const LU>(K, out.report);
  const auto t0 = Clock::now();
  out.x = lu->solve_all(B, false);
  for (int k = 0; k < B.cols(); ++k)
    if (!out.report.failed && !(backward_error(K, out.x.col(k), B.col(k)) <= refine_above))
      out.x.col(k) = lu->solve_all(B.col(k), true);
  out.report.solve_seconds = seconds_since(t0);
  if (keep) *keep = std::move(lu);
  return out;
}

}  // namespace

Backend parse_backend(const std::string& name) {
  if (name == "auto" || name == "automatic") return Backend::automatic;
  if (name == "cholmod") return Backend::cholmod;
  if (name == "mumps") return Backend::mumps;
  if (name == "umfpack") return Backend::umfpack;
  if (name == "eigen") return Backend::eigen;
  if (name == "iterative") return Backend::iterative;
  if (name == "cg") return Backend::cg;
  if (name == "bicgstab") return Backend::bicgstab;
  if (name == "gmres") return Backend::gmres;
  if (name == "gamg") return Backend::gamg;
  throw std::invalid_argument("solver: unknown backend '" + name +
                              "' (cholmod, mumps, umfpack, eigen, iterative, cg, bicgstab, gmres, gamg or auto)");
}

std::string to_string(Backend b) {
  switch (b) {
    case Backend::automatic: return "auto";
    case Backend::cholmod: return "cholmod";
    case Backend::mumps: return "mumps";
    case Backend::umfpack: return "umfpack";
    case Backend::eigen: return "eigen";
    case Backend::iterative: return "iterative";
    case Backend::cg: return "cg";
    case Backend::bicgstab: return "bicgstab";
    case Backend::gmres: return "gmres";
    case Backend::gamg: return "gamg";
  }
  return "?";
}

bool is_iterative(Backend b) {
  return b == Backend::iterative || b == Backend::cg || b == Backend::bicgstab || b == Backend::gmres ||
         b == Backend::gamg;
}

Preconditioner parse_preconditioner(const std::string& name) {
  if (name == "auto" || name == "automatic") return Preconditioner::automatic;
  if (name == "jacobi") return Preconditioner::jacobi;
  if (name == "block-jacobi") return Preconditioner::block_jacobi;
  if (name == "ichol") return Preconditioner::incomplete_cholesky;
  if (name == "ilut") return Preconditioner::incomplete_lut;
  throw std::invalid_argument("preconditioner: unknown value '" + name + "' (auto, jacobi, block-jacobi, ichol, ilut)");
}

std::string to_string(Preconditioner p) {
  switch (p) {
    case Preconditioner::automatic: return "auto";
    case Preconditioner::jacobi: return "jacobi";
    case Preconditioner::block_jacobi: return "block-jacobi";
    case Preconditioner::incomplete_cholesky: return "ichol";
    case Preconditioner::incomplete_lut: return "ilut";
  }
  return "?";
}

double backward_error(const SparseMatrix& K, const Eigen::MatrixXd& x, const Eigen::MatrixXd& B) {
  double k_inf = 0;
  {
    Eigen::VectorXd row_sums = Eigen::VectorXd::Zero(K.rows());
    for (int j = 0; j < K.outerSize(); ++j)
      for (SparseMatrix::InnerIterator it(K, j); it; ++it) row_sums[it.row()] += std::abs(it.value());
    k_inf = row_sums.size() ? row_sums.maxCoeff() : 0.0;
  }
  const Eigen::MatrixXd r = K * x - B;
  double worst = 0;
  for (int c = 0; c < B.cols(); ++c) {
    const double denom = k_inf * x.col(c).cwiseAbs().maxCoeff() + B.col(c).cwiseAbs().maxCoeff();
    const double e = r.col(c).cwiseAbs().maxCoeff();
    worst = std::max(worst, denom > 0 ? e / denom : (e > 0 ? INFINITY : 0.0));
    if (!std::isfinite(e)) worst = INFINITY;
  }
  return worst;
}

Solution solve(const SparseMatrix& K, const Eigen::MatrixXd& B, Backend backend, bool symmetric,
               const IterativeOptions& iterative, std::shared_ptr<const Factor>* keep) {
  if (keep) keep->reset();
  if (K.rows() == 0) {
    Solution empty;
    empty.x = Eigen::MatrixXd::Zero(0, B.cols());
    empty.report.backend = to_string(backend);
    empty.report.residual = 0;
    return empty;
  }
  if (backend == Backend::automatic) backend = symmetric ? Backend::cholmod : Backend::mumps;
  if (backend == Backend::iterative) backend = symmetric ? Backend::cg : Backend::bicgstab;
  if ((backend == Backend::cholmod || backend == Backend::cg) && !symmetric)
    throw std::invalid_argument("solver: " + to_string(backend) + " needs a symmetric K, and this one is not "
                                "(prestress or sliding terms); use --solver mumps, umfpack, eigen or iterative (bicgstab)");
  Solution s;
  switch (backend) {
    case Backend::cholmod: s = solve_cholmod(K, B, keep); break;
    case Backend::mumps: s = solve_lu<MumpsFactor>(K, B, keep); break;
    case Backend::umfpack: s = solve_lu<LuFactor>(K, B, keep); break;
    case Backend::cg:
    case Backend::bicgstab:
    case Backend::gmres: s = solve_iterative(K, B, backend, iterative); break;
    case Backend::gamg: s = solve_gamg(K, B, symmetric, iterative); break;
    default: s = solve_eigen(K, B, symmetric);
  }
  const auto t0 = Clock::now();
  s.report.residual = s.report.failed && !s.x.allFinite() ? INFINITY : backward_error(K, s.x, B);
  s.report.check_seconds = seconds_since(t0);
  return s;
}

}  // namespace stiff
