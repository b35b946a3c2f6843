// Iterative solves of K X = B (solvers.hpp): Eigen's ConjugateGradient, BiCGSTAB and
// (unsupported) GMRES, each column from a zero guess to a relative residual ||K x - b||_2 / ||b||_2.
// The achieved residual is measured afresh after the iteration, not taken from the recurrence.
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/IterativeSolvers>

#include "libstiff/linear/solvers.hpp"
#include "libstiff/solve/stopwatch.hpp"

namespace stiff {

namespace {

// Block Jacobi: the inverse of each diagonal block of K (a particle's translations and rotations
// together), applied block by block. Blocks are set with set_blocks before compute; without, 3x3.
// A singular block (not expected: floppy spins are tethered) falls back to its diagonal.
class BlockJacobi {
 public:
  using StorageIndex = int;
  enum { ColsAtCompileTime = Eigen::Dynamic, MaxColsAtCompileTime = Eigen::Dynamic };

  void set_blocks(const std::vector<int>& starts) { starts_ = starts; }

  template <typename MatType>
  BlockJacobi& analyzePattern(const MatType&) { return *this; }

  template <typename MatType>
  BlockJacobi& factorize(const MatType& mat) {
    const int n = static_cast<int>(mat.rows());
    std::vector<int> starts = starts_;
    if (starts.empty())
      for (int k = 0; k < n; k += 3) starts.push_back(k);
    first_.clear();
    inverse_.clear();
    offset_.clear();
    std::size_t total = 0;
    for (std::size_t b = 0; b < starts.size(); ++b) {
      const int begin = starts[b], end = b + 1 < starts.size() ? starts[b + 1] : n;
      if (end <= begin) continue;
      first_.push_back(begin);
      offset_.push_back(total);
      total += static_cast<std::size_t>((end - begin) * (end - begin));
    }
    first_.push_back(n);
    inverse_.resize(total);
    for (std::size_t b = 0; b + 1 < first_.size(); ++b) {
      const int begin = first_[b], size = first_[b + 1] - begin;
      Eigen::MatrixXd D = Eigen::MatrixXd::Zero(size, size);
      for (int c = 0; c < size; ++c)
        for (typename MatType::InnerIterator it(mat, begin + c); it; ++it)
          if (it.row() >= begin && it.row() < begin + size) D(it.row() - begin, c) = it.value();
      Eigen::FullPivLU<Eigen::MatrixXd> lu(D);
      Eigen::MatrixXd inv;
      if (lu.isInvertible()) {
        inv = lu.inverse();
      } else {
        inv = Eigen::MatrixXd::Zero(size, size);
        for (int a = 0; a < size; ++a) inv(a, a) = D(a, a) != 0 ? 1.0 / D(a, a) : 1.0;
      }
      Eigen::Map<Eigen::MatrixXd>(inverse_.data() + offset_[b], size, size) = inv;
    }
    return *this;
  }

  template <typename MatType>
  BlockJacobi& compute(const MatType& mat) { return analyzePattern(mat).factorize(mat); }

  template <typename Rhs>
  Eigen::VectorXd solve(const Rhs& b) const {
    Eigen::VectorXd x(b.size());
    for (std::size_t k = 0; k + 1 < first_.size(); ++k) {
      const int begin = first_[k], size = first_[k + 1] - begin;
      x.segment(begin, size).noalias() =
          Eigen::Map<const Eigen::MatrixXd>(inverse_.data() + offset_[k], size, size) * b.segment(begin, size);
    }
    return x;
  }

  Eigen::ComputationInfo info() const { return Eigen::Success; }

 private:
  std::vector<int> starts_, first_;
  std::vector<std::size_t> offset_;
  std::vector<double> inverse_;
};

// Runs one Eigen iterative solver over the columns of B and fills the report.
template <class Solver>
Solution run(Solver& solver, const SparseMatrix& K, const Eigen::MatrixXd& B, const IterativeOptions& opt,
             Solution out) {
  const int n = static_cast<int>(K.rows());
  out.report.tolerance = opt.tolerance;
  out.report.max_iterations = opt.max_iterations > 0 ? opt.max_iterations : 2 * n;
  solver.setTolerance(opt.tolerance);
  solver.setMaxIterations(out.report.max_iterations);
  auto t0 = Clock::now();
  solver.analyzePattern(K);
  out.report.analyse_seconds = seconds_since(t0);
  t0 = Clock::now();
  solver.factorize(K);
  out.report.factorise_seconds = seconds_since(t0);
  if (solver.info() != Eigen::Success) {
    out.report.failed = true;
    out.report.problem = "the " + out.report.preconditioner + " preconditioner could not be computed for K";
    out.x = Eigen::MatrixXd::Constant(B.rows(), B.cols(), std::nan(""));
    out.report.converged = false;
    return out;
  }
  out.x.resize(B.rows(), B.cols());
  out.report.relative_residual = 0;
  t0 = Clock::now();
  for (int c = 0; c < B.cols(); ++c) {
    const Eigen::VectorXd b = B.col(c);
    const double bn = b.norm();
    if (bn == 0) {  // Eigen returns x = 0 for b = 0; say so without iterating
      out.x.col(c).setZero();
      out.report.column_iterations.push_back(0);
      continue;
    }
    out.x.col(c) = solver.solve(b);
    const int it = static_cast<int>(solver.iterations());
    out.report.column_iterations.push_back(it);
    out.report.iterations = std::max(out.report.iterations, it);
    const double rel = (K * out.x.col(c) - b).norm() / bn;
    out.report.relative_residual = std::max(out.report.relative_residual, std::isfinite(rel) ? rel : INFINITY);
    // Eigen's own test is on the recurrence's residual; the fresh one may exceed it by round-off.
    if (!(rel <= 2 * opt.tolerance) || solver.info() == Eigen::NumericalIssue) out.report.converged = false;
  }
  out.report.solve_seconds = seconds_since(t0);
  return out;
}

template <template <class, class> class Method, class Pre>
Solution with_preconditioner(const SparseMatrix& K, const Eigen::MatrixXd& B, const IterativeOptions& opt,
                             Solution out) {
  Method<SparseMatrix, Pre> solver;
  if constexpr (std::is_same_v<Pre, BlockJacobi>) solver.preconditioner().set_blocks(opt.block_starts);
  if constexpr (std::is_same_v<Pre, Eigen::IncompleteLUT<double>>) {
    solver.preconditioner().setDroptol(opt.ilut_drop_tolerance);
    solver.preconditioner().setFillfactor(opt.ilut_fill_factor);
  }
  if constexpr (std::is_same_v<Method<SparseMatrix, Pre>, Eigen::GMRES<SparseMatrix, Pre>>)
    solver.set_restart(opt.gmres_restart);
  return run(solver, K, B, opt, std::move(out));
}

// ConjugateGradient with both triangles (K is stored full) as a two-parameter template.
template <class M, class P>
using CG = Eigen::ConjugateGradient<M, Eigen::Lower | Eigen::Upper, P>;
template <class M, class P>
using BiCGSTAB = Eigen::BiCGSTAB<M, P>;
template <class M, class P>
using GMRES = Eigen::GMRES<M, P>;

template <template <class, class> class Method>
Solution dispatch(const SparseMatrix& K, const Eigen::MatrixXd& B, const IterativeOptions& opt, Preconditioner p,
                  Solution out) {
  out.report.preconditioner = to_string(p);
  out.report.ordering =
      p == Preconditioner::incomplete_cholesky || p == Preconditioner::incomplete_lut ? "AMD" : "none";
  switch (p) {
    case Preconditioner::jacobi:
      return with_preconditioner<Method, Eigen::DiagonalPreconditioner<double>>(K, B, opt, std::move(out));
    case Preconditioner::block_jacobi: return with_preconditioner<Method, BlockJacobi>(K, B, opt, std::move(out));
    case Preconditioner::incomplete_cholesky:
      return with_preconditioner<Method, Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>>>(
          K, B, opt, std::move(out));
    case Preconditioner::incomplete_lut:
      return with_preconditioner<Method, Eigen::IncompleteLUT<double>>(K, B, opt, std::move(out));
    case Preconditioner::automatic: break;
  }
  throw std::logic_error("iterative solve: no preconditioner chosen");
}

}  // namespace

Solution solve_iterative(const SparseMatrix& K, const Eigen::MatrixXd& B, Backend backend,
                         const IterativeOptions& opt) {
  if (!(opt.tolerance > 0 && opt.tolerance < 1))
    throw std::invalid_argument("tolerance: " + std::to_string(opt.tolerance) + " is not in (0, 1)");
  Solution out;
  out.report.backend = to_string(backend);
  struct Threads {  // scoped: Eigen's thread count is process-wide
    int saved = Eigen::nbThreads();
    explicit Threads(int n) { if (n > 0) Eigen::setNbThreads(n); }
    ~Threads() { Eigen::setNbThreads(saved); }
  } threads(opt.threads);
  Preconditioner p = opt.preconditioner;
  switch (backend) {
    case Backend::cg:
      if (p == Preconditioner::automatic) p = Preconditioner::block_jacobi;
      if (p == Preconditioner::incomplete_lut)
        throw std::invalid_argument("preconditioner: ilut is not symmetric; cg takes jacobi, block-jacobi or ichol");
      out.report.method = "preconditioned conjugate gradients";
      return dispatch<CG>(K, B, opt, p, std::move(out));
    case Backend::bicgstab:
      if (p == Preconditioner::automatic) p = Preconditioner::block_jacobi;
      out.report.method = "preconditioned BiCGSTAB";
      return dispatch<BiCGSTAB>(K, B, opt, p, std::move(out));
    case Backend::gmres:
      if (p == Preconditioner::automatic) p = Preconditioner::block_jacobi;
      out.report.method = "preconditioned GMRES(" + std::to_string(opt.gmres_restart) + ")";
      return dispatch<GMRES>(K, B, opt, p, std::move(out));
    default: break;
  }
  throw std::invalid_argument("solve_iterative: " + to_string(backend) + " is not an iterative backend");
}

}  // namespace stiff
