// LU factors of a general K by UMFPACK (METIS ordering), the LU backend on request.
#include <cmath>
#include <stdexcept>
#include <string>

extern "C" {
#include <umfpack.h>
}

#include "libstiff/linear/solvers.hpp"
#include "libstiff/solve/stopwatch.hpp"

namespace stiff {

namespace {

std::string umfpack_ordering(double o) {
  switch (static_cast<int>(o)) {
    case UMFPACK_ORDERING_CHOLMOD: return "CHOLMOD (AMD/COLAMD, then METIS if better)";
    case UMFPACK_ORDERING_AMD: return "AMD";
    case UMFPACK_ORDERING_GIVEN: return "given";
    case UMFPACK_ORDERING_METIS: return "METIS";
    case UMFPACK_ORDERING_BEST: return "best";
    case UMFPACK_ORDERING_NONE: return "none";
    default: return "unknown";
  }
}

}  // namespace

LuFactor::LuFactor(const SparseMatrix& K, SolverReport& report) : K_(K) {
  report.backend = "umfpack";
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  umfpack_di_defaults(control);
  // METIS: UMFPACK's default (AMD on K + K^T) fills in badly on a 3D contact network, several
  // times the factor memory of a nested-dissection ordering.
  control[UMFPACK_ORDERING] = UMFPACK_ORDERING_METIS;
  const int n = static_cast<int>(K_.rows());
  const int* Ap = K_.outerIndexPtr();
  const int* Ai = K_.innerIndexPtr();
  const double* Ax = K_.valuePtr();
  void* symbolic = nullptr;
  auto t0 = Clock::now();
  int status = umfpack_di_symbolic(n, n, Ap, Ai, Ax, &symbolic, control, info);
  report.analyse_seconds = seconds_since(t0);
  if (status != UMFPACK_OK) throw std::runtime_error("umfpack_di_symbolic failed (status " + std::to_string(status) + ")");
  const double numeric_bytes_estimate = info[UMFPACK_NUMERIC_SIZE_ESTIMATE] * info[UMFPACK_SIZE_OF_UNIT];
  t0 = Clock::now();
  status = umfpack_di_numeric(Ap, Ai, Ax, symbolic, &numeric_, control, info);
  report.factorise_seconds = seconds_since(t0);
  umfpack_di_free_symbolic(&symbolic);
  report.ordering = umfpack_ordering(info[UMFPACK_ORDERING_USED]);
  const int strategy = static_cast<int>(info[UMFPACK_STRATEGY_USED]);
  report.method = std::string("LU (") + (strategy == UMFPACK_STRATEGY_SYMMETRIC ? "symmetric" : "unsymmetric") +
                  " strategy)";
  report.rcond = info[UMFPACK_RCOND];
  report.factor_nonzeros = info[UMFPACK_LNZ] + info[UMFPACK_UNZ];
  report.flops = info[UMFPACK_FLOPS];
  if (status == UMFPACK_WARNING_singular_matrix) {
    report.failed = true;
    report.problem = "K is singular (UMFPACK found a zero pivot)";
  } else if (status != UMFPACK_OK) {
    umfpack_di_free_numeric(&numeric_);
    if (status == UMFPACK_ERROR_out_of_memory)
      throw std::runtime_error("umfpack_di_numeric: out of memory for the LU factors of K (" + std::to_string(n) +
                               " unknowns; estimated up to " + std::to_string(numeric_bytes_estimate / 1e9) +
                               " GB); use --geometric off (symmetric K, CHOLMOD) or a smaller packing");
    throw std::runtime_error("umfpack_di_numeric failed (status " + std::to_string(status) + ")");
  }
}

LuFactor::~LuFactor() {
  if (numeric_) umfpack_di_free_numeric(&numeric_);
}

Eigen::MatrixXd LuFactor::solve_all(const Eigen::MatrixXd& B, bool refine) const {
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  umfpack_di_defaults(control);
  control[UMFPACK_IRSTEP] = refine ? 2 : 0;  // 2 is UMFPACK's default
  Eigen::MatrixXd X(B.rows(), B.cols());
  for (Eigen::Index k = 0; k < B.cols(); ++k)  // UMFPACK solves one right-hand side at a time
    umfpack_di_solve(UMFPACK_A, K_.outerIndexPtr(), K_.innerIndexPtr(), K_.valuePtr(), X.col(k).data(),
                     B.col(k).data(), numeric_, control, info);
  return X;
}

}  // namespace stiff
