// Cholesky factors LL^T of a symmetric K by CHOLMOD (supernodal, its default orderings).
#include <cmath>
#include <stdexcept>
#include <string>

#include "libstiff/linear/cholmod_view.hpp"
#include "libstiff/linear/direct_backends.hpp"
#include "libstiff/linear/solvers.hpp"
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

}  // namespace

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

}  // namespace stiff
