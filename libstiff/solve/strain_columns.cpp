// The six strain columns of a prepared system solved at once: one factorisation (or one iterative
// solve) for all of them, the fallbacks when the backend refuses K, and the checks of the answer.
#include <algorithm>
#include <cmath>

#include "libstiff/network/floppy.hpp"
#include "libstiff/solve/steps.hpp"
#include "libstiff/solve/stopwatch.hpp"

namespace stiff {

namespace {

// Below this the backend's reciprocal condition estimate means "numerically singular".
constexpr double singular_rcond = 1e-13;
// Tether for a globally singular K, relative to its largest diagonal entry.
constexpr double tether_scale = 1e-9;

}  // namespace

void check_solution(const DofMap& dofs, const PreparedSystem& sys, const std::vector<int>& cols, const Eigen::MatrixXd& x,
                    bool inexact, ColumnsSolved& out) {
  const SparseMatrix& K = sys.assembly.K;
  Eigen::MatrixXd L(K.rows(), static_cast<Eigen::Index>(cols.size())), L_scaled(L.rows(), L.cols());
  for (std::size_t k = 0; k < cols.size(); ++k) {
    L.col(k) = sys.assembly.load.col(cols[k]);
    L_scaled.col(k) = sys.L_scaled.col(cols[k]);
  }
  const Eigen::MatrixXd X = sys.D.asDiagonal() * x;
  // An inexact solve leaves a residual r on the tethered system; the force a tether carries is
  // then uncertain by |v . r| (exactly that for a symmetric K), which must not read as excitation.
  Eigen::MatrixXd tethered_residual;
  if (inexact) tethered_residual = sys.K_solve * x - L_scaled;
  if (!out.modes.empty())
    measure_mode_excitation(out.modes, dofs, X, L, sys.mean_radius, inexact ? &tethered_residual : nullptr);
  // The answer is that of the untethered network only if the load lies in K's range.
  const Eigen::MatrixXd r = K * X - L;
  for (int c = 0; c < L.cols(); ++c) {
    const double ln = L.col(c).norm();
    const double rn = r.col(c).norm();
    if (ln > 0) out.residual = std::max(out.residual, rn / ln);
    else if (rn > 0) out.residual = std::max(out.residual, rn / (K.norm() * X.col(c).norm()));
  }
  if (!std::isfinite(out.residual)) out.residual = INFINITY;
  // The part of that residual the solver itself leaves (the tethered system's, in the same
  // units): an iterative solve to a loose tolerance is not an excited floppy mode.
  if (inexact && x.allFinite()) {
    const Eigen::MatrixXd r_solver = sys.D.cwiseInverse().asDiagonal() * tethered_residual;
    for (int c = 0; c < L.cols(); ++c)
      if (L.col(c).norm() > 0) out.solver_residual = std::max(out.solver_residual, r_solver.col(c).norm() / L.col(c).norm());
  }
}

ColumnsSolved solve_columns(PreparedSystem& sys, const DofMap& dofs, const SolveOptions& opt, Timings& t,
                            std::shared_ptr<const Factor>* keep) {
  ColumnsSolved out;
  out.modes = sys.modes;
  const SparseMatrix& K_solve = sys.K_solve;
  const Eigen::MatrixXd& L_scaled = sys.L_scaled;
  const bool iterative = sys.iterative;
  const bool symmetric = sys.assembly.symmetric;
  const IterativeOptions& iopt = sys.iterative_options;
  Solution s = solve(K_solve, L_scaled, opt.backend, symmetric, iopt, keep);
  auto numerically_singular = [](const SolverReport& r) {
    return r.failed || (std::isfinite(r.rcond) && r.rcond < singular_rcond) || !std::isfinite(r.residual);
  };
  auto add_times = [&](const SolverReport& r) {
    t.analyse += r.analyse_seconds;
    t.factorise += r.factorise_seconds;
    t.solve += r.solve_seconds;
    t.checks += r.check_seconds;
  };
  add_times(s.report);
  if (numerically_singular(s.report)) {
    if (keep) keep->reset();
    out.warnings.push_back(s.report.failed ? s.report.problem
                                           : "K is numerically singular (" + s.report.backend + " rcond " +
                                                 sci(s.report.rcond) + ")");
    // A symmetric K that CHOLMOD refuses may be indefinite but regular (prestress can make a
    // network unstable): LU answers that; a truly singular one is tethered below.
    const Backend lu_backend = opt.backend == Backend::umfpack ? Backend::umfpack : Backend::mumps;
    if (s.report.backend != "umfpack" && s.report.backend != "mumps" && !iterative) {
      Solution lu = solve(K_solve, L_scaled, lu_backend, false, {}, keep);
      add_times(lu.report);
      if (!numerically_singular(lu.report)) {
        out.warnings.push_back("solved by " + lu.report.backend + " LU instead: K is regular but not positive definite "
                               "(an unstable network, or negative prestress stiffness)");
        s = lu;
      } else if (keep) {
        keep->reset();
      }
    }
    if (numerically_singular(s.report)) {
      double dmax = 0;
      for (int k = 0; k < K_solve.rows(); ++k) dmax = std::max(dmax, std::abs(K_solve.coeff(k, k)));
      out.tether = tether_scale * dmax;
      SparseMatrix I(K_solve.rows(), K_solve.cols());
      I.setIdentity();
      const SparseMatrix K_tethered = K_solve + out.tether * I;
      // An iterative backend stays iterative: the tether is what makes its system regular.
      s = iterative ? solve(K_tethered, L_scaled, opt.backend, symmetric, iopt)
                    : solve(K_tethered, L_scaled, lu_backend, false, {}, keep);
      add_times(s.report);
      out.singular = true;
      out.warnings.push_back("K is singular beyond the local spin modes (collective floppy modes): solved with a "
                             "tether of " + sci(out.tether) + " N/m on every unknown");
    }
  }
  if (iterative && !s.report.converged)
    out.warnings.push_back("the iterative solver (" + s.report.backend + ", " + s.report.preconditioner +
                           ") did not reach the tolerance " + sci(s.report.tolerance) + " within " +
                           std::to_string(s.report.max_iterations) + " iterations (relative residual " +
                           sci(s.report.relative_residual) + "): A is not determined to that tolerance");
  out.report = s.report;
  const auto t_check = Clock::now();
  out.X = sys.D.asDiagonal() * s.x;
  check_solution(dofs, sys, {0, 1, 2, 3, 4, 5}, s.x, iterative, out);
  out.converged = !iterative || s.report.converged;
  t.checks += seconds_since(t_check);
  move_assembly(sys.assembly, out.assembly);
  return out;
}

void report_solve(const ColumnsSolved& solved, StaticSolveResult& R) {
  R.asymmetry = solved.assembly.asymmetry;
  R.floppy_modes = solved.modes;
  R.singular = solved.singular;
  R.global_tether = solved.tether;
  R.residual = solved.residual;
  R.solver = solved.report;
  for (const auto& w : solved.warnings) R.warnings.push_back(w);
}

}  // namespace stiff
