#include "libstiff/linear/solvers.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

extern "C" {
#include <umfpack.h>
}

#include "libstiff/linear/cholmod_view.hpp"
#include "libstiff/solve/stopwatch.hpp"

namespace stiff {

namespace {

std::string cholmod_ordering(int o) {
  switch (o) {
    case CHOLMOD_NATURAL: return "natural";
    case CHOLMOD_GIVEN: return "given";
    case CHOLMOD_AMD: return "AMD";
    case CHOLMOD_METIS: return "METIS";
    case CHOLMOD_NESDIS: return "NESDIS";
    case CHOLMOD_COLAMD: return "COLAMD";
    default: return "unknown (" + std::to_string(o) + ")";
  }
}

Solution solve_cholmod(const SparseMatrix& K, const Eigen::MatrixXd& B, std::shared_ptr<const Factor>* keep) {
  Solution out;
  auto f = std::make_shared<const CholeskyFactor>(K, out.report);
  if (out.report.failed) {
    out.x = Eigen::MatrixXd::Constant(B.rows(), B.cols(), std::nan(""));
    return out;
  }
  const auto t0 = Clock::now();
  out.x = f->solve_all(B);
  out.report.solve_seconds = seconds_since(t0);
  if (keep) *keep = std::move(f);
  return out;
}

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

struct CholeskyFactor::Cholmod {
  cholmod_common common;
  cholmod_factor* L = nullptr;
};

CholeskyFactor::CholeskyFactor(const SparseMatrix& K, SolverReport& report)
    : cholmod_(std::make_unique<Cholmod>()), rows_(static_cast<int>(K.rows())) {
  report.backend = "cholmod";
  cholmod_common& c = cholmod_->common;
  cholmod_start(&c);
  c.quick_return_if_not_posdef = 1;
  c.print = 0;  // failures are reported through SolverReport, not printed
  // Always LL^T: a simplicial LDL^T would factorise an indefinite K without complaint, and
  // "not positive definite" is a diagnostic we owe the user (an unstable network).
  c.supernodal = CHOLMOD_SUPERNODAL;
  cholmod_sparse A = cholmod_view(K, 1);  // upper triangle
  auto t0 = Clock::now();
  cholmod_factor*& L = cholmod_->L;
  L = cholmod_analyze(&A, &c);
  report.analyse_seconds = seconds_since(t0);
  if (!L) {
    cholmod_finish(&c);
    throw std::runtime_error("cholmod_analyze failed (status " + std::to_string(c.status) + ")");
  }
  report.ordering = cholmod_ordering(L->ordering);
  t0 = Clock::now();
  cholmod_factorize(&A, L, &c);
  report.factorise_seconds = seconds_since(t0);
  report.method = L->is_super ? "supernodal LL^T" : (L->is_ll ? "simplicial LL^T" : "simplicial LDL^T");
  report.factor_nonzeros = c.lnz;
  report.flops = c.fl;
  if (c.status == CHOLMOD_NOT_POSDEF || L->minor < L->n) {
    report.failed = true;
    report.problem = "K is not positive definite (CHOLMOD stopped at column " + std::to_string(L->minor) + " of " +
                     std::to_string(L->n) + ")";
    return;
  }
  report.rcond = cholmod_rcond(L, &c);
}

CholeskyFactor::~CholeskyFactor() {
  cholmod_free_factor(&cholmod_->L, &cholmod_->common);
  cholmod_finish(&cholmod_->common);
}

Eigen::MatrixXd CholeskyFactor::solve_all(const Eigen::MatrixXd& B) const {
  Eigen::MatrixXd rhs = B;
  cholmod_dense b = cholmod_view(rhs);
  cholmod_dense* X = cholmod_solve(CHOLMOD_A, cholmod_->L, &b, &cholmod_->common);
  Eigen::MatrixXd x = Eigen::Map<Eigen::MatrixXd>(static_cast<double*>(X->x), B.rows(), B.cols());
  cholmod_free_dense(&X, &cholmod_->common);
  return x;
}

Eigen::VectorXd CholeskyFactor::solve(const Eigen::VectorXd& b) const { return solve_all(b); }

LuFactor::LuFactor(const SparseMatrix& K, SolverReport& report) : K_(K) {
  report.backend = "umfpack";
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  umfpack_di_defaults(control);
  // METIS: UMFPACK's default (AMD on K + K^T) fills in badly on a 3D contact network; at 10,000
  // spheres it wants ~12 GB for the factors against ~1.4 GB with METIS (bench/README.md).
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
  throw std::invalid_argument("solver: unknown backend '" + name +
                              "' (cholmod, mumps, umfpack, eigen, iterative, cg, bicgstab, gmres or auto)");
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
  }
  return "?";
}

bool is_iterative(Backend b) {
  return b == Backend::iterative || b == Backend::cg || b == Backend::bicgstab || b == Backend::gmres;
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
    default:
      s = symmetric ? solve_eigen<Eigen::SimplicialLDLT<SparseMatrix, Eigen::Upper>>(K, B, "simplicial LDL^T")
                    : solve_eigen<Eigen::SparseLU<SparseMatrix, Eigen::COLAMDOrdering<int>>>(K, B, "supernodal LU");
  }
  const auto t0 = Clock::now();
  s.report.residual = s.report.failed && !s.x.allFinite() ? INFINITY : backward_error(K, s.x, B);
  s.report.check_seconds = seconds_since(t0);
  return s;
}

}  // namespace stiff
