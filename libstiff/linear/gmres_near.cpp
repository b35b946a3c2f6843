// Systems near a factorised one (solvers.hpp, solve_near): restarted GMRES, preconditioned on the
// right by the nearby factors, several systems in lockstep.
//
// Why in lockstep: an iteration's cost is one application of the factors, and that is bound by
// streaming them from memory (10,000 spheres: ~1 GB of MUMPS factors, 0.10 s for one right-hand
// side, 0.23 s for six). Several systems' vectors share one multi-right-hand-side solve.
// Why on the right: GMRES then minimises the true residual ||b - K x||, so the stopping test is on
// the quantity asked for (Eigen's left-preconditioned GMRES stopped on ||M^-1 r||, up to 100x
// below it, and had to be restarted to a tighter inner tolerance).
#include <cmath>
#include <stdexcept>

#include "libstiff/linear/solvers.hpp"
#include "libstiff/solve/stopwatch.hpp"

namespace stiff {

namespace {

// One system's Arnoldi basis V, preconditioned basis Z = M^-1 V, Hessenberg H (kept triangular by
// Givens rotations as it grows) and the rotated right-hand side g of the small least-squares problem.
struct Run {
  const NearbySystem* system = nullptr;
  Eigen::VectorXd x;
  Eigen::MatrixXd V, Z, H;
  Eigen::VectorXd g, c, s;
  double bn = 0, relative = INFINITY;
  int iterations = 0, j = 0;  // total, and within the current cycle
  bool done = false, in_cycle = false, converged = false;
};

// Starts a cycle from the current x, or ends the run when x is good enough or the budget is spent.
void start_cycle(Run& r, double tolerance, int restart) {
  const NearbySystem& sys = *r.system;
  const Eigen::VectorXd res = sys.b - *sys.K * r.x;
  const double beta = res.norm();
  r.relative = beta / r.bn;
  if (!std::isfinite(r.relative) || r.relative <= tolerance || r.iterations >= sys.max_iterations) {
    r.done = true;
    r.converged = r.relative <= tolerance;
    return;
  }
  const Eigen::Index n = res.size();
  if (r.V.cols() != restart + 1) {
    r.V.resize(n, restart + 1);
    r.Z.resize(n, restart);
    r.H.resize(restart + 1, restart);
    r.g.resize(restart + 1);
    r.c.resize(restart);
    r.s.resize(restart);
  }
  r.H.setZero();
  r.g.setZero();
  r.g[0] = beta;
  r.V.col(0) = res / beta;
  r.j = 0;
  r.in_cycle = true;
}

// x += Z y with H y = g on the cycle's j columns.
void end_cycle(Run& r) {
  if (r.j > 0) {
    const Eigen::VectorXd y =
        r.H.topLeftCorner(r.j, r.j).triangularView<Eigen::Upper>().solve(r.g.head(r.j));
    r.x += r.Z.leftCols(r.j) * y;
  }
  r.in_cycle = false;
}

// One Arnoldi step on z = M^-1 v_j (modified Gram-Schmidt, twice: the basis must stay orthogonal to
// round-off when K is ill-conditioned). Returns false when the cycle ends.
bool arnoldi_step(Run& r, const Eigen::VectorXd& z, double tolerance, int restart) {
  const int j = r.j;
  r.Z.col(j) = z;
  Eigen::VectorXd w = *r.system->K * z;
  for (int pass = 0; pass < 2; ++pass)
    for (int l = 0; l <= j; ++l) {
      const double h = r.V.col(l).dot(w);
      r.H(l, j) += h;
      w -= h * r.V.col(l);
    }
  const double h_next = w.norm();
  r.H(j + 1, j) = h_next;
  for (int l = 0; l < j; ++l) {  // earlier rotations on the new column
    const double a = r.H(l, j), b = r.H(l + 1, j);
    r.H(l, j) = r.c[l] * a + r.s[l] * b;
    r.H(l + 1, j) = -r.s[l] * a + r.c[l] * b;
  }
  const double a = r.H(j, j), b = r.H(j + 1, j);
  const double rho = std::hypot(a, b);
  r.c[j] = rho > 0 ? a / rho : 1.0;
  r.s[j] = rho > 0 ? b / rho : 0.0;
  r.H(j, j) = rho;
  r.H(j + 1, j) = 0;
  r.g[j + 1] = -r.s[j] * r.g[j];
  r.g[j] *= r.c[j];
  ++r.j;
  ++r.iterations;
  // The recurrence's residual |g_{j+1}| is the true one in exact arithmetic; the true residual is
  // measured at the next cycle's start, which also ends the run.
  const bool small = std::abs(r.g[j + 1]) <= 0.5 * tolerance * r.bn;
  const bool breakdown = !(h_next > 1e-14 * rho);
  if (small || breakdown || r.j == restart || r.iterations >= r.system->max_iterations) return false;
  r.V.col(j + 1) = w / h_next;
  return true;
}

}  // namespace

std::vector<Solution> solve_near(const std::vector<NearbySystem>& systems, const Factor& base, double tolerance,
                                 int restart) {
  if (!(restart > 0)) throw std::invalid_argument("solve_near: restart must be positive");
  const auto t0 = Clock::now();
  std::vector<Run> runs(systems.size());
  for (std::size_t i = 0; i < systems.size(); ++i) {
    const NearbySystem& sys = systems[i];
    if (sys.K->rows() != base.rows() || sys.b.size() != base.rows() || sys.x0.size() != base.rows())
      throw std::invalid_argument("solve_near: a system does not match the base factors' size");
    Run& r = runs[i];
    r.system = &sys;
    r.bn = sys.b.norm();
    r.x = r.bn > 0 ? sys.x0 : Eigen::VectorXd::Zero(sys.b.size());
    if (r.bn == 0) r.done = r.converged = true, r.relative = 0;
  }
  while (true) {
    std::vector<Run*> active;
    for (Run& r : runs) {
      if (!r.done && !r.in_cycle) start_cycle(r, tolerance, restart);
      if (r.in_cycle) active.push_back(&r);
    }
    if (active.empty()) break;
    // One cycle of every active run, their preconditioner solves together.
    while (!active.empty()) {
      Eigen::MatrixXd v(base.rows(), static_cast<Eigen::Index>(active.size()));
      for (std::size_t k = 0; k < active.size(); ++k) v.col(k) = active[k]->V.col(active[k]->j);
      const Eigen::MatrixXd z = base.solve_block(v);
      std::vector<Run*> still;
      for (std::size_t k = 0; k < active.size(); ++k) {
        if (arnoldi_step(*active[k], z.col(k), tolerance, restart)) still.push_back(active[k]);
        else end_cycle(*active[k]);
      }
      active.swap(still);
    }
  }
  const double seconds = seconds_since(t0);
  std::vector<Solution> out(systems.size());
  for (std::size_t i = 0; i < systems.size(); ++i) {
    SolverReport& rep = out[i].report;
    rep.backend = "gmres";
    rep.method = "GMRES(" + std::to_string(restart) + "), right-preconditioned by the factors of a nearby K";
    rep.preconditioner = "nearby factors";
    rep.tolerance = tolerance;
    rep.max_iterations = systems[i].max_iterations;
    rep.iterations = runs[i].iterations;
    rep.column_iterations = {runs[i].iterations};
    rep.relative_residual = std::isfinite(runs[i].relative) ? runs[i].relative : INFINITY;
    rep.converged = runs[i].converged;
    rep.solve_seconds = seconds / static_cast<double>(systems.size());  // shares of the lockstep run
    out[i].x = std::move(runs[i].x);
  }
  return out;
}

}  // namespace stiff
