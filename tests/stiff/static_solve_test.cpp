// The solve end to end: backends agree; A equals the finite-difference stress response of
// libdem's force routine along the solved increment; Newton with the exact Jacobian converges
// quadratically; bounds hold at equilibrium.
#include <gtest/gtest.h>

#include <cmath>

#include "libstiff/network/network.hpp"
#include "libstiff/network/rattlers.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "libstiff/tensor/voigt.hpp"
#include "tests/stiff/packings.hpp"

namespace {

using namespace stiff_test;
using stiff::Matrix6;

const double R = 1e-4;

// Overlaps about 4e-3 R; jitter and history small beside them, so every lattice contact stays
// closed and (with mu = 10) none reaches the cap.
dem::State disordered(const dem::HertzMindlin& law, unsigned seed, double history = 2e-4) {
  std::mt19937_64 rng(seed);
  const dem::State s = disordered_fcc(3, 2 * R * (1 - 2e-3), R, 2e-4, 1e-3, law, rng);
  return law.friction > 0 ? with_tangential_history(s, law, history * R, rng) : s;
}

std::size_t n_at_cap(const stiff::ContactNetwork& net) {
  std::size_t n = 0;
  for (auto f : net.sliding) n += f;
  return n;
}

stiff::StaticSolveResult run(const stiff::ContactNetwork& net, bool geometric, stiff::Backend b,
                             stiff::ContactMode mode = stiff::ContactMode::frozen) {
  stiff::SolveOptions o;
  o.geometric = geometric;
  o.backend = b;
  o.contacts = mode;
  return stiff::static_solve(net, o);
}

double rel(const Matrix6& a, const Matrix6& b) { return (a - b).norm() / b.norm(); }

// Tangential forces make the Love-Weber sum non-symmetric away from moment balance: the stress
// reported must be exactly symmetric, and exactly the sum's symmetric part (not a half-updated one).
TEST(StaticSolve, StressIsTheSymmetricPartOfTheLoveWeberSum) {
  const auto law = glass(10.0);
  const auto net = stiff::network_from_state(disordered(law, 23, 1e-3), law);
  const stiff::RattlerRemoval rattlers = stiff::remove_rattlers(net);
  dem::Mat3 sum = dem::Mat3::Zero();
  for (std::size_t c = 0; c < net.n_contacts(); ++c)
    if (rattlers.active_contact[c]) sum -= net.contact_force(c) * net.branch[c].transpose() / net.volume();
  const dem::Mat3 symmetric_part = 0.5 * (sum + sum.transpose());
  ASSERT_GT((sum - sum.transpose()).norm(), 1e-6 * sum.norm());  // the case this test is about
  const auto r = run(net, false, stiff::Backend::cholmod);
  EXPECT_EQ(r.stress, r.stress.transpose());
  EXPECT_LT((r.stress - symmetric_part).norm(), 1e-14 * sum.norm());
  EXPECT_NEAR(r.pressure, -symmetric_part.trace() / 3, 1e-14 * sum.norm());
}

TEST(StaticSolve, BackendsAgreeSymmetric) {
  const auto law = glass(10.0);
  const auto net = stiff::network_from_state(disordered(law, 21), law);
  const auto c = run(net, false, stiff::Backend::cholmod);
  const auto u = run(net, false, stiff::Backend::umfpack);
  const auto e = run(net, false, stiff::Backend::eigen);
  EXPECT_EQ(c.solver.backend, "cholmod");
  EXPECT_EQ(u.solver.backend, "umfpack");
  EXPECT_EQ(e.solver.backend, "eigen");
  EXPECT_LT(rel(u.A, c.A), 1e-10);
  EXPECT_LT(rel(e.A, c.A), 1e-10);
  EXPECT_LT(c.residual, 1e-10);
  EXPECT_GT(c.solver.rcond, 1e-12);
  EXPECT_GT(rel(c.A_affine, c.A), 1e-3);  // disorder: the relaxation is not affine
  EXPECT_LT(stiff::major_symmetry_defect(c.A), 1e-10);
}

TEST(StaticSolve, BackendsAgreeNonSymmetricAndCholmodRefuses) {
  const auto law = glass(10.0);
  const auto net = stiff::network_from_state(disordered(law, 22), law);
  const auto u = run(net, true, stiff::Backend::umfpack);
  const auto e = run(net, true, stiff::Backend::eigen);
  const auto m = run(net, true, stiff::Backend::automatic);
  EXPECT_GT(u.asymmetry, 1e-8);  // the carried tangential forces make K non-symmetric
  EXPECT_EQ(m.solver.backend, "mumps");
  EXPECT_EQ(m.solver.ordering, "METIS");
  EXPECT_LT(m.residual, 1e-12);
  EXPECT_LT(rel(e.A, u.A), 1e-10);
  EXPECT_LT(rel(m.A, u.A), 1e-10);
  EXPECT_THROW(run(net, true, stiff::Backend::cholmod), std::invalid_argument);
}

// Stress response of libdem's own residual along column m's solved increment.
Eigen::Matrix<double, 6, 1> fd_column(const dem::State& base, const dem::HertzMindlin& law,
                                      const stiff::StaticSolveResult& r, int m, double h, bool one_sided) {
  const bool rot = r.rotations;
  const int per = rot ? 6 : 3;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(per * base.particles.size());
  for (std::size_t p = 0; p < base.particles.size(); ++p) {
    if (r.dofs.translation[p] >= 0) q.segment<3>(per * p) = r.fluctuations.col(m).segment<3>(r.dofs.translation[p]);
    if (rot && r.dofs.rotation[p] >= 0)
      q.segment<3>(per * p + 3) = r.fluctuations.col(m).segment<3>(r.dofs.rotation[p]);
  }
  auto stress_at = [&](double t) {
    return stiff::voigt_of_symmetric_part(
        love_weber_stress(increment(base, law, t * q, rot, t * stiff::unit_strain(m))));
  };
  if (one_sided) return (-3 * stress_at(0) + 4 * stress_at(h) - stress_at(2 * h)) / (2 * h);
  return (stress_at(h) - stress_at(-h)) / (2 * h);
}

// The consistent iteration's break-even count comes from work counts alone: the MUMPS factors of
// the 10,000-sphere reference star 3 (3.7e11 flops, 1.2e8 entries) give what timing the solves there
// gave (222); a Cholesky factor is used twice per solve; no counts, no cap; tiny factors, the floor.
TEST(StaticSolve, BreakEvenIterationsFromWorkCounts) {
  stiff::SolverReport r;
  r.backend = "mumps";
  r.flops = 3.7e11;
  r.factor_nonzeros = 1.2e8;
  EXPECT_NEAR(stiff::break_even_iterations(r), 222, 2);
  r.backend = "cholmod";
  EXPECT_NEAR(stiff::break_even_iterations(r), 111, 1);
  r.flops = 0;
  EXPECT_EQ(stiff::break_even_iterations(r), 1000);
  r.flops = 1e6;
  r.factor_nonzeros = 1e4;
  EXPECT_EQ(stiff::break_even_iterations(r), 20);
}

TEST(StaticSolve, TensorIsTheStressResponseOfTheForceRoutine) {
  const auto law = glass(10.0);
  const dem::State s = disordered(law, 23);
  const auto net = stiff::network_from_state(s, law);
  ASSERT_EQ(n_at_cap(net), 0u);
  ASSERT_EQ(net.n_contacts(), 6 * net.n_particles());
  const auto r = run(net, true, stiff::Backend::automatic);
  double worst = 0;
  for (int m = 0; m < 6; ++m)
    worst = std::max(worst, (fd_column(s, law, r, m, 1e-8, false) - r.A.col(m)).norm() / r.A.norm());
  std::printf("  max_m |A e_m - FD|/|A| = %.2e\n", worst);
  EXPECT_LT(worst, 1e-7);
}

TEST(StaticSolve, SlidingTensorIsTheOneSidedResponseWhenConsistent) {
  const auto law = glass(0.3);
  dem::State s = disordered(law, 24, 8e-4);  // large enough that some contacts reach the cap
  const auto net = stiff::network_from_state(s, law);
  const std::size_t n_cap = n_at_cap(net);
  ASSERT_GT(n_cap, 5u);
  stiff::SolveOptions o;
  o.contacts = stiff::ContactMode::sliding;
  o.direction = stiff::Direction::loading;
  o.consistent = true;
  const auto r = stiff::static_solve(net, o);
  EXPECT_EQ(r.solver.backend, "mumps");
  double worst = 0;
  for (int m = 0; m < 6; ++m) {
    EXPECT_TRUE(r.consistency[m].converged);
    EXPECT_EQ(r.consistency[m].n_stop_sliding + r.consistency[m].n_start_sliding, 0);
    worst = std::max(worst, (fd_column(s, law, r, m, 1e-9, true) - r.A.col(m)).norm() / r.A.norm());
  }
  std::printf("  sliding, consistent: max_m |A e_m - one-sided FD|/|A| = %.2e; sliding contacts %zu of %zu\n", worst,
              n_cap, net.n_contacts());
  EXPECT_LT(worst, 1e-6);
  // Without the iteration the report counts the contacts that would stop sliding.
  o.consistent = false;
  const auto plain = stiff::static_solve(net, o);
  int stops = 0;
  for (const auto& c : plain.consistency) stops += c.n_stop_sliding;
  EXPECT_GT(stops, 0);
  EXPECT_GT(stiff::major_symmetry_defect(plain.A), 1e-4);
}

TEST(StaticSolve, NewtonWithTheExactJacobianConvergesQuadratically) {
  const auto law = glass(0.0);
  std::mt19937_64 rng(31);
  const Relaxed relaxed = relax_newton(disordered_fcc(3, 2 * R * (1 - 2e-3), R, 2e-4, 1e-3, law, rng), law);
  std::printf("  Newton: unbalanced force ratio");
  for (double u : relaxed.unbalanced) std::printf(" %.1e", u);
  std::printf("\n");
  ASSERT_LT(relaxed.unbalanced.back(), 1e-10);  // round-off floor ~1e-12
  EXPECT_LE(relaxed.iterations, 8);
  // Quadratic: each error roughly the square of the one before, once in the basin.
  for (std::size_t k = 1; k + 1 < relaxed.unbalanced.size(); ++k)
    if (relaxed.unbalanced[k] < 1e-3 && relaxed.unbalanced[k + 1] > 1e-11)
      EXPECT_LT(relaxed.unbalanced[k + 1], 100 * relaxed.unbalanced[k] * relaxed.unbalanced[k]);
}

TEST(StaticSolve, BulkModulusBetweenReussAndVoigtAtEquilibrium) {
  for (double mu : {0.0, 10.0}) {
    SCOPED_TRACE(mu);
    const auto law = glass(mu);
    std::mt19937_64 rng(32);
    dem::State s = disordered_fcc(3, 2 * R * (1 - 2e-3), R, 2e-4, 1e-3, law, rng);
    if (mu > 0) s = with_tangential_history(s, law, 2e-4 * R, rng);
    const Relaxed relaxed = relax_newton(s, law);
    ASSERT_LT(relaxed.unbalanced.back(), 1e-10);  // round-off floor ~1e-12
    const auto net = stiff::network_from_state(relaxed.state, law);
    const auto r = run(net, false, stiff::Backend::automatic);
    EXPECT_LT(r.unbalanced_force_ratio, 1e-10);
    const double B = stiff::bulk_modulus(r.A), BV = stiff::bulk_modulus(r.A_affine);
    const double BR = stiff::reuss_bulk_bound(net, {});
    std::printf("  mu %.0f: Reuss %.6e <= B %.6e <= Voigt %.6e\n", mu, BR, B, BV);
    EXPECT_LE(BR, B * (1 + 1e-12));
    EXPECT_LE(B, BV * (1 + 1e-12));
    EXPECT_LT(stiff::shear_modulus(r.A), stiff::shear_modulus(r.A_affine));
  }
}

}  // namespace
