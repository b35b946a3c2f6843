// solve_near (libstiff/linear/gmres_near.cpp): several systems, each a low-rank change of one factorised
// matrix, by right-preconditioned GMRES in lockstep. Exact arithmetic ends a system of rank-r change
// within r + 1 iterations; the answers must match direct solves, each system must stop on its own
// true residual, and a system given too few iterations must say it did not converge.
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "libstiff/linear/solvers.hpp"

namespace {

using stiff::SparseMatrix;

// A non-symmetric, diagonally dominant sparse matrix: a 1D chain with unequal couplings.
SparseMatrix chain(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.5, 1.5);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 4.0 + u(rng));
    if (i > 0) t.emplace_back(i, i - 1, -u(rng));
    if (i + 1 < n) t.emplace_back(i, i + 1, -0.5 * u(rng));
  }
  SparseMatrix K(n, n);
  K.setFromTriplets(t.begin(), t.end());
  K.makeCompressed();
  return K;
}

// K plus `rank` sparse rank-one terms a b^T, each on a few neighbouring unknowns (as a contact's).
SparseMatrix changed(const SparseMatrix& K, int rank, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> at(0, static_cast<int>(K.rows()) - 3);
  std::normal_distribution<double> g;
  SparseMatrix out = K;
  for (int k = 0; k < rank; ++k) {
    const int i = at(rng);
    std::vector<Eigen::Triplet<double>> t;
    double a[3], b[3];
    for (double& v : a) v = g(rng);
    for (double& v : b) v = g(rng);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t.emplace_back(i + r, i + c, a[r] * b[c]);
    SparseMatrix D(K.rows(), K.cols());
    D.setFromTriplets(t.begin(), t.end());
    out += D;
  }
  out.makeCompressed();
  return out;
}

// The base matrix of a test and its MUMPS factors.
struct Base {
  SparseMatrix K;
  stiff::SolverReport report;
  std::unique_ptr<stiff::MumpsFactor> factor;
  Base(int n, std::mt19937_64& rng) : K(chain(n, rng)), factor(std::make_unique<stiff::MumpsFactor>(K, report)) {}
};

TEST(GmresNear, LowRankChangesConvergeWithinRankPlusOneAndMatchDirect) {
  std::mt19937_64 rng(7);
  const int n = 400;
  const Base b0(n, rng);
  ASSERT_FALSE(b0.report.failed);
  const SparseMatrix& K0 = b0.K;
  const stiff::MumpsFactor& base = *b0.factor;
  const std::vector<int> ranks = {0, 1, 4, 12};
  std::vector<SparseMatrix> Ks;
  for (int r : ranks) Ks.push_back(changed(K0, r, rng));
  std::vector<stiff::NearbySystem> systems;
  for (std::size_t k = 0; k < Ks.size(); ++k)
    systems.push_back({&Ks[k], Eigen::VectorXd::Random(n), Eigen::VectorXd::Zero(n), 200});
  const auto out = stiff::solve_near(systems, base, 1e-12, 50);
  ASSERT_EQ(out.size(), Ks.size());
  for (std::size_t k = 0; k < Ks.size(); ++k) {
    const auto direct = stiff::solve(Ks[k], systems[k].b, stiff::Backend::mumps, false);
    EXPECT_TRUE(out[k].report.converged) << "rank " << ranks[k];
    EXPECT_LE(out[k].report.iterations, ranks[k] + 1) << "rank " << ranks[k];
    EXPECT_LE((Ks[k] * out[k].x - systems[k].b).norm() / systems[k].b.norm(), 1e-12);
    EXPECT_LT((out[k].x - direct.x).norm() / direct.x.norm(), 1e-10) << "rank " << ranks[k];
  }
  // A good guess is kept: the exact answer as x0 needs no iteration.
  const auto again = stiff::solve_near({{&Ks[3], systems[3].b, out[3].x, 200}}, base, 1e-12, 50);
  EXPECT_EQ(again[0].report.iterations, 0);
}

TEST(GmresNear, TooFewIterationsIsReportedNotConverged) {
  std::mt19937_64 rng(8);
  const int n = 300;
  const Base b0(n, rng);
  ASSERT_FALSE(b0.report.failed);
  const stiff::MumpsFactor& base = *b0.factor;
  const SparseMatrix K = changed(b0.K, 30, rng);
  // Restart 5 and a cap of 8: GMRES(5) cannot resolve a rank-30 change in 8 iterations.
  const auto out = stiff::solve_near({{&K, Eigen::VectorXd::Ones(n), Eigen::VectorXd::Zero(n), 8}}, base, 1e-12, 5);
  EXPECT_FALSE(out[0].report.converged);
  EXPECT_EQ(out[0].report.iterations, 8);
  EXPECT_GT(out[0].report.relative_residual, 1e-12);
  EXPECT_NEAR(out[0].report.relative_residual, (K * out[0].x - Eigen::VectorXd::Ones(n)).norm() / std::sqrt(n), 1e-14);
}

}  // namespace
