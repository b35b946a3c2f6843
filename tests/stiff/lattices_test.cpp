// Periodic lattices whose response is affine by symmetry: the relaxed tensor, the affine tensor
// and the closed form from K_N, K_T and the spacing must agree. Simple cubic networks have
// collective floppy modes (rolling gears with friction, sliding planes without), which must be
// reported and must not spoil A, since the strain load does not excite them.
#include <gtest/gtest.h>

#include <cmath>

#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "tests/stiff/packings.hpp"

namespace {

using namespace stiff_test;
using stiff::Matrix6;

const double R = 1e-4;
const double d = 2 * R * (1 - 1e-3);  // overlap 2e-3 R

double rel(const Matrix6& a, const Matrix6& b) { return (a - b).norm() / b.norm(); }

Matrix6 cubic(double c11, double c12, double c44) {
  Matrix6 a = Matrix6::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a(i, j) = i == j ? c11 : c12;
  for (int k = 3; k < 6; ++k) a(k, k) = c44;
  return a;
}

struct Springs {
  double K_N, K_T;
};
Springs springs_of(const stiff::ContactNetwork& net) { return {net.normal_stiffness[0], net.tangential_stiffness[0]}; }

stiff::StaticSolveResult solve(const stiff::ContactNetwork& net, bool geometric,
                               stiff::Backend backend = stiff::Backend::automatic) {
  stiff::SolveOptions o;
  o.geometric = geometric;
  o.backend = backend;
  return stiff::static_solve(net, o);
}

TEST(Lattices, FccFrozenIsAffineAndMatchesClosedForm) {
  const auto law = glass(1.0);
  const auto net = stiff::network_from_state(fcc_lattice(3, d, R, law), law);
  ASSERT_EQ(net.n_contacts(), 6 * net.n_particles());
  const auto [K_N, K_T] = springs_of(net);
  // Per particle volume d^3/sqrt(2), 12 neighbours along <110>.
  const Matrix6 closed = cubic(std::sqrt(2.0) * (K_N + K_T) / d, (K_N - K_T) / (std::sqrt(2.0) * d),
                               (K_N + K_T) / (std::sqrt(2.0) * d));
  const auto r = solve(net, false);
  std::printf("  FCC frozen: |A - A_affine|/|A| = %.2e, |A - closed|/|closed| = %.2e, rcond %.2e\n",
              rel(r.A, r.A_affine), rel(r.A, closed), r.solver.rcond);
  EXPECT_LT(rel(r.A, r.A_affine), 1e-8);
  EXPECT_LT(rel(r.A_affine, closed), 1e-8);
  EXPECT_LT(rel(r.A, closed), 1e-8);
  EXPECT_EQ(r.solver.backend, "cholmod");
  EXPECT_FALSE(r.singular);
  EXPECT_TRUE(r.defined);
  EXPECT_TRUE(r.floppy_modes.empty());
  EXPECT_EQ(r.n_rattlers, 0u);

  // With the prestress terms the response is still affine by symmetry.
  const auto g = solve(net, true);
  EXPECT_LT(rel(g.A, g.A_affine), 1e-8);
  EXPECT_GT(rel(g.A, r.A), 1e-5);  // and the terms are there
}

TEST(Lattices, FccFrictionlessClosedForm) {
  const auto law = glass(0.0);
  const auto net = stiff::network_from_state(fcc_lattice(3, d, R, law), law);
  ASSERT_FALSE(net.rotations());
  const double K_N = net.normal_stiffness[0];
  const Matrix6 closed = cubic(std::sqrt(2.0) * K_N / d, K_N / (std::sqrt(2.0) * d), K_N / (std::sqrt(2.0) * d));
  const auto r = solve(net, false);
  EXPECT_EQ(r.n_unknowns, 3 * (net.n_particles() - 1));
  EXPECT_LT(rel(r.A, closed), 1e-8);
  EXPECT_LT(rel(r.A, r.A_affine), 1e-8);
}

TEST(Lattices, SimpleCubicFrictionalGearModesReportedAnswerRight) {
  const auto law = glass(1.0);
  const auto net = stiff::network_from_state(simple_cubic(4, d, R, law), law);
  const auto [K_N, K_T] = springs_of(net);
  const Matrix6 closed = cubic(K_N / d, 0.0, K_T / (2 * d));
  const auto r = solve(net, false);
  // Spins alternating like meshed gears in each layer load no contact: K is singular.
  EXPECT_TRUE(r.singular);
  EXPECT_TRUE(r.defined);
  EXPECT_FALSE(r.warnings.empty());
  EXPECT_LT((r.A - closed).norm() / closed.norm(), 1e-8);
}

TEST(Lattices, SimpleCubicFrictionlessIsFloppyNotGarbage) {
  const auto law = glass(0.0);
  const auto net = stiff::network_from_state(simple_cubic(4, d, R, law), law);
  const double K_N = net.normal_stiffness[0];
  const Matrix6 closed = cubic(K_N / d, 0.0, 0.0);  // no shear stiffness at all
  for (auto backend : {stiff::Backend::automatic, stiff::Backend::eigen, stiff::Backend::umfpack}) {
    SCOPED_TRACE(stiff::to_string(backend));
    const auto r = solve(net, false, backend);
    EXPECT_TRUE(r.singular);
    EXPECT_TRUE(r.defined);
    EXPECT_TRUE(r.A.allFinite());
    EXPECT_LT((r.A - closed).norm() / closed.norm(), 1e-8);
  }
  // Prestress makes the transverse stiffness negative: K is regular but indefinite, and the
  // report says so (CHOLMOD refuses, LU answers).
  const auto g = solve(net, true);
  bool said = false;
  for (const auto& w : g.warnings) {
    said |= w.find("not positive definite") != std::string::npos;
  }
  EXPECT_TRUE(said);
  EXPECT_LT((g.A - g.A_affine).norm() / g.A_affine.norm(), 1e-8);
}

}  // namespace
