// Metamorphic relations: what must not change A, and how a rotation must change it.
#include <gtest/gtest.h>

#include <cmath>

#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "tests/stiff/packings.hpp"

namespace {

using namespace stiff_test;
using stiff::Matrix6;

const double R = 1e-4;

// A frictional, disordered network with stored tangential forces: K is non-symmetric with the
// prestress terms on, so every convention (signs of pairs, shifts, frames) is exercised.
dem::State base_state(const dem::HertzMindlin& law) {
  std::mt19937_64 rng(41);
  const dem::State s = disordered_fcc(3, 2 * R * (1 - 2e-3), R, 2e-4, 1e-3, law, rng);
  return with_tangential_history(s, law, 2e-4 * R, rng);
}

Matrix6 solve_A(const dem::State& s, const dem::HertzMindlin& law, bool geometric = true) {
  stiff::SolveOptions o;
  o.geometric = geometric;
  return stiff::static_solve(stiff::network_from_state(s, law), o).A;
}

double rel(const Matrix6& a, const Matrix6& b) { return (a - b).norm() / b.norm(); }

TEST(Metamorphic, RotatingThePackingRotatesA) {
  const auto law = glass(10.0);
  const dem::State s = base_state(law);
  const Mat3 Q = Eigen::AngleAxisd(0.7, Vec3(1, 2, -0.5).normalized()).toRotationMatrix();
  dem::State r = s;
  r.cell.H = Q * s.cell.H;  // reduced positions unchanged: every branch turns by Q
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    r.history.tangential_force[k] = Q * s.history.tangential_force[k];
    r.history.normal[k] = Q * s.history.normal[k];
  }
  for (bool geometric : {true, false}) {
    const double e = rel(solve_A(r, law, geometric), stiff::rotate(solve_A(s, law, geometric), Q));
    std::printf("  rotation, geometric %d: %.2e\n", geometric, e);
    EXPECT_LT(e, 1e-8);
  }
}

TEST(Metamorphic, RelabellingParticlesAndSwappingPairsChangesNothing) {
  const auto law = glass(10.0);
  const dem::State s = base_state(law);
  const std::size_t n = s.particles.size();
  std::vector<std::int32_t> perm(n);
  for (std::size_t a = 0; a < n; ++a) perm[a] = static_cast<std::int32_t>((a * 37 + 11) % n);  // 37 coprime to 108
  dem::State r = s;
  for (std::size_t a = 0; a < n; ++a) {
    r.particles.position[perm[a]] = s.particles.position[a];
    r.particles.radius[perm[a]] = s.particles.radius[a];
  }
  // Every other pair is listed the other way round: l, n, the force on `second` and the shift
  // all change sign.
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    std::int32_t i = perm[s.pairs.first[k]], j = perm[s.pairs.second[k]];
    dem::Int3 shift = s.pairs.shift[k];
    if (k % 2) {
      std::swap(i, j);
      shift = -shift;
      r.history.tangential_force[k] = -s.history.tangential_force[k];
      r.history.normal[k] = -s.history.normal[k];
    }
    r.pairs.first[k] = i;
    r.pairs.second[k] = j;
    r.pairs.shift[k] = shift;
  }
  const double e = rel(solve_A(r, law), solve_A(s, law));
  std::printf("  relabelling: %.2e\n", e);
  EXPECT_LT(e, 1e-10);
}

TEST(Metamorphic, ShiftingThePeriodicOriginChangesNothing) {
  const auto law = glass(10.0);
  const dem::State s = base_state(law);
  const Vec3 c(0.37, -0.61, 0.13);  // reduced
  dem::State r = s;
  std::vector<dem::Int3> wrap(s.particles.size());
  for (std::size_t a = 0; a < s.particles.size(); ++a) {
    const Vec3 moved = s.particles.position[a] + c;
    const Vec3 f(std::floor(moved.x()), std::floor(moved.y()), std::floor(moved.z()));
    r.particles.position[a] = moved - f;
    wrap[a] = f.cast<int>();
  }
  // l = H (s_j + shift - s_i) is kept by shift' = shift + w_j - w_i.
  for (std::size_t k = 0; k < s.pairs.size(); ++k)
    r.pairs.shift[k] = s.pairs.shift[k] + wrap[s.pairs.second[k]] - wrap[s.pairs.first[k]];
  const double e = rel(solve_A(r, law), solve_A(s, law));
  std::printf("  origin shift: %.2e\n", e);
  EXPECT_LT(e, 1e-10);
}

TEST(Metamorphic, FrozenWithoutPrestressIsMajorSymmetric) {
  const auto law = glass(10.0);
  const dem::State s = base_state(law);
  const double off = stiff::major_symmetry_defect(solve_A(s, law, false));
  const double on = stiff::major_symmetry_defect(solve_A(s, law, true));
  std::printf("  major symmetry defect: prestress off %.2e, on %.2e\n", off, on);
  EXPECT_LT(off, 1e-10);
  EXPECT_GT(on, 1e-6);  // the Cauchy-stress tangent with prestress loses it by O(p/K)
}

}  // namespace
