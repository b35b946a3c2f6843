// The iterative backends (CG, BiCGSTAB, GMRES with their preconditioners) against the direct
// ones on the same networks: A converges to the direct A as the tolerance shrinks; floppy modes
// are tethered and diagnosed as on the direct path; running out of iterations is reported
// (defined = false and a warning), never silent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "tests/stiff/packings.hpp"

namespace {

using namespace stiff_test;
using stiff::Matrix6;

const double R = 1e-4;

dem::State disordered(const dem::HertzMindlin& law, unsigned seed) {
  std::mt19937_64 rng(seed);
  const dem::State s = disordered_fcc(3, 2 * R * (1 - 2e-3), R, 2e-4, 1e-3, law, rng);
  return with_tangential_history(s, law, 2e-4 * R, rng);
}

double rel(const Matrix6& a, const Matrix6& b) { return (a - b).norm() / b.norm(); }

stiff::StaticSolveResult run(const stiff::ContactNetwork& net, bool geometric, stiff::Backend b, double tolerance = 1e-8,
                             stiff::Preconditioner p = stiff::Preconditioner::automatic, int cap = 0) {
  stiff::SolveOptions o;
  o.geometric = geometric;
  o.backend = b;
  o.iterative.tolerance = tolerance;
  o.iterative.preconditioner = p;
  o.iterative.max_iterations = cap;
  return stiff::static_solve(net, o);
}

bool warned(const stiff::StaticSolveResult& r, const std::string& what) {
  for (const auto& w : r.warnings)
    if (w.find(what) != std::string::npos) return true;
  return false;
}

// Error against the direct A at each tolerance: small at 1e-10 and shrinking with the tolerance.
void expect_converges(const stiff::ContactNetwork& net, bool geometric, stiff::Backend backend, stiff::Preconditioner p,
                      const Matrix6& A_direct) {
  double previous = INFINITY;
  for (double tol : {1e-2, 1e-4, 1e-6, 1e-8, 1e-10}) {
    const auto r = run(net, geometric, backend, tol, p);
    const double e = rel(r.A, A_direct);
    std::printf("  %s/%s tol %.0e: iterations %d, relative residual %.2e, |A - A_direct|/|A_direct| %.2e\n",
                r.solver.backend.c_str(), r.solver.preconditioner.c_str(), tol, r.solver.iterations,
                r.solver.relative_residual, e);
    EXPECT_TRUE(r.solver.converged) << tol;
    EXPECT_TRUE(r.defined) << tol;
    EXPECT_LE(r.solver.relative_residual, 2 * tol);
    EXPECT_LE(e, 3 * previous + 1e-14) << tol;  // monotone up to the iteration's wobble
    EXPECT_LT(e, 10 * tol) << tol;              // A's error follows the residual's (K well conditioned here)
    previous = std::min(previous, e);
  }
  EXPECT_LT(previous, 1e-8);
}

TEST(Iterative, ConjugateGradientsConvergeToCholmod) {
  const auto law = glass(10.0);
  const auto net = stiff::network_from_state(disordered(law, 31), law);
  const auto direct = run(net, false, stiff::Backend::cholmod);
  for (auto p : {stiff::Preconditioner::jacobi, stiff::Preconditioner::block_jacobi,
                 stiff::Preconditioner::incomplete_cholesky})
    expect_converges(net, false, stiff::Backend::cg, p, direct.A);
  EXPECT_EQ(run(net, false, stiff::Backend::iterative).solver.backend, "cg");
}

TEST(Iterative, BicgstabAndGmresConvergeToUmfpack) {
  const auto law = glass(10.0);
  const auto net = stiff::network_from_state(disordered(law, 32), law);
  const auto direct = run(net, true, stiff::Backend::umfpack);
  ASSERT_GT(direct.asymmetry, 1e-8);
  expect_converges(net, true, stiff::Backend::bicgstab, stiff::Preconditioner::block_jacobi, direct.A);
  expect_converges(net, true, stiff::Backend::gmres, stiff::Preconditioner::block_jacobi, direct.A);
  const auto ilut = run(net, true, stiff::Backend::bicgstab, 1e-10, stiff::Preconditioner::incomplete_lut);
  EXPECT_LT(rel(ilut.A, direct.A), 1e-8);
  EXPECT_EQ(run(net, true, stiff::Backend::iterative).solver.backend, "bicgstab");
  // CG needs a symmetric K, as CHOLMOD does.
  EXPECT_THROW(run(net, true, stiff::Backend::cg), std::invalid_argument);
}

// PETSc's multigrid with the rigid-body near-null space: the same A as the direct solves, symmetric
// (CG) and with the prestress terms (GMRES), and on the sliding K.
TEST(Iterative, GamgConvergesToTheDirectSolves) {
  if (!stiff::gamg_available()) GTEST_SKIP() << "built without PETSc";
  const auto law = glass(10.0);
  const auto net = stiff::network_from_state(disordered(law, 35), law);
  expect_converges(net, false, stiff::Backend::gamg, stiff::Preconditioner::automatic,
                   run(net, false, stiff::Backend::cholmod).A);
  expect_converges(net, true, stiff::Backend::gamg, stiff::Preconditioner::automatic,
                   run(net, true, stiff::Backend::umfpack).A);
  EXPECT_EQ(run(net, true, stiff::Backend::gamg).solver.backend, "gamg");
  // The fifth of the contacts most loaded tangentially put at the cap of a mu chosen for that.
  stiff::ContactNetwork at_cap = net;
  std::vector<double> ratio;
  for (std::size_t c = 0; c < net.n_contacts(); ++c)
    if (net.normal_force[c] > 0) ratio.push_back(net.tangential_force[c].norm() / net.normal_force[c]);
  std::sort(ratio.begin(), ratio.end());
  at_cap.friction = ratio[ratio.size() * 4 / 5];
  for (std::size_t c = 0; c < net.n_contacts(); ++c)
    if (net.normal_force[c] > 0 && net.tangential_force[c].norm() >= at_cap.friction * net.normal_force[c]) {
      at_cap.sliding[c] = 1;
      at_cap.tangential_force[c] *= at_cap.friction * net.normal_force[c] / net.tangential_force[c].norm();
    }
  stiff::SolveOptions o;
  o.contacts = stiff::ContactMode::sliding;
  o.backend = stiff::Backend::umfpack;
  const auto direct = stiff::static_solve(at_cap, o);
  ASSERT_GT(direct.n_sliding, 10u);
  o.backend = stiff::Backend::gamg;
  o.iterative.tolerance = 1e-8;
  const auto r = stiff::static_solve(at_cap, o);
  std::printf("  sliding (%zu contacts at the cap): gamg iterations %d, |A - A_direct|/|A_direct| %.2e\n",
              direct.n_sliding, r.solver.iterations, rel(r.A, direct.A));
  EXPECT_TRUE(r.solver.converged);
  EXPECT_LT(rel(r.A, direct.A), 1e-7);
}

TEST(Iterative, IterationCapIsReportedNotSilent) {
  const auto law = glass(10.0);
  const auto net = stiff::network_from_state(disordered(law, 33), law);
  const auto r = run(net, false, stiff::Backend::cg, 1e-10, stiff::Preconditioner::jacobi, 3);
  EXPECT_FALSE(r.solver.converged);
  EXPECT_EQ(r.solver.max_iterations, 3);
  EXPECT_LE(r.solver.iterations, 3);
  EXPECT_GT(r.solver.relative_residual, 1e-10);
  EXPECT_FALSE(r.defined);
  EXPECT_TRUE(warned(r, "did not reach the tolerance"));
}

// Simple cubic with friction: collective gear modes (the direct path tethers K globally). The
// load lies in K's range, so a Krylov method converges without that tether, to the same A.
TEST(Iterative, CollectiveFloppyModesOfSimpleCubic) {
  const auto law = glass(1.0);
  const auto net = stiff::network_from_state(simple_cubic(4, 2 * R * (1 - 1e-3), R, law), law);
  const auto direct = run(net, false, stiff::Backend::automatic);
  ASSERT_TRUE(direct.singular);
  const auto r = run(net, false, stiff::Backend::cg, 1e-10);
  std::printf("  simple cubic: iterations %d, relative residual %.2e, |A - A_direct|/|A_direct| %.2e\n",
              r.solver.iterations, r.solver.relative_residual, rel(r.A, direct.A));
  for (const auto& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  EXPECT_TRUE(r.solver.converged);
  EXPECT_TRUE(r.defined);
  EXPECT_LT(rel(r.A, direct.A), 1e-8);
}

TEST(Iterative, ToleranceOutOfRangeThrows) {
  const auto law = glass(10.0);
  const auto net = stiff::network_from_state(disordered(law, 34), law);
  EXPECT_THROW(run(net, false, stiff::Backend::cg, 0.0), std::invalid_argument);
  EXPECT_THROW(run(net, false, stiff::Backend::cg, 1.5), std::invalid_argument);
}

}  // namespace
