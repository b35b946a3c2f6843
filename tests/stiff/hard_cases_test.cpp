// docs/design.md "Numerical honesty": each hard case gives the right answer or a clear diagnostic.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>

#include "libstiff/assembly/assembly.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/network/rattlers.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "tests/stiff/packings.hpp"

namespace {

using namespace stiff_test;
using stiff::Matrix6;

const double R = 1e-4;
const double d = 2 * R * (1 - 2e-3);

double rel(const Matrix6& a, const Matrix6& b) { return (a - b).norm() / b.norm(); }

stiff::StaticSolveResult solve(const stiff::ContactNetwork& net, bool geometric = false,
                               stiff::Backend b = stiff::Backend::automatic) {
  stiff::SolveOptions o;
  o.geometric = geometric;
  o.backend = b;
  return stiff::static_solve(net, o);
}

// FCC lattice with two small spheres in one octahedral hole, in a chain: lattice site - A - B.
// B has one contact, A two (one of them B): removal must take B, then A.
TEST(HardCases, RattlerChainRemovedIteratively) {
  const auto law = glass(1.0);
  const dem::State lattice = fcc_lattice(3, d, R, law);
  const double a = d * std::sqrt(2.0);
  std::vector<Vec3> x;
  std::vector<double> r;
  for (std::size_t k = 0; k < lattice.particles.size(); ++k) {
    x.push_back(lattice.cell.H * lattice.particles.position[k]);
    r.push_back(R);
  }
  const Vec3 site = a * (Vec3(1.5, 1, 1) + Vec3(0.25, 0.25, 0.25));  // octahedral hole, neighbours at +-a/2 e1
  const Vec3 e(1, 0, 0);
  const double rs = 0.2 * R, gap = 0.5 * a;
  const Vec3 xa = site + e * (gap - R - rs + 2e-3 * R);
  const Vec3 xb = xa - e * (2 * rs - 2e-3 * R);
  x.push_back(xa), r.push_back(rs);
  x.push_back(xb), r.push_back(rs);
  const dem::State s = make_state(lattice.cell.H, x, r, law);
  const auto net = stiff::network_from_state(s, law);
  const auto removal = stiff::remove_rattlers(net);
  EXPECT_EQ(removal.n_rattlers, 2u);
  EXPECT_GE(removal.passes, 2);
  EXPECT_FALSE(removal.active_particle[x.size() - 1]);
  EXPECT_FALSE(removal.active_particle[x.size() - 2]);
  // And A is that of the lattice alone.
  const auto with = solve(net), without = solve(stiff::network_from_state(lattice, law));
  EXPECT_EQ(with.n_rattlers, 2u);
  EXPECT_LT(rel(with.A, without.A), 1e-12);
}

// A sphere held by two diametrically opposite contacts (a network built in code): its spin about
// the line of the contacts loads nothing. It must be found, reported as not excited, and the
// answer must equal the minimum-norm solution of the singular system.
TEST(HardCases, ParticleHeldByTwoContacts) {
  const auto law = glass(1.0);
  const dem::State lattice = fcc_lattice(3, d, R, law);
  stiff::ContactNetwork net = stiff::network_from_state(lattice, law);
  const double a = d * std::sqrt(2.0);
  const Vec3 site = a * (Vec3(1.5, 1, 1) + Vec3(0.25, 0.25, 0.25));
  const auto host = net.n_particles();
  net.position.push_back(site + Vec3(0, 0, 0));
  net.radius.push_back(0.5 * a - R + 2e-3 * R);
  net.id.push_back(static_cast<std::int64_t>(host));
  // Its two neighbours along e1.
  std::vector<std::int32_t> ends;
  for (std::size_t p = 0; p < host; ++p)
    if ((net.position[p] - site).cross(Vec3(1, 0, 0)).norm() < 1e-3 * R && (net.position[p] - site).norm() < a)
      ends.push_back(static_cast<std::int32_t>(p));
  ASSERT_EQ(ends.size(), 2u);
  const double overlap = 2e-3 * R, R_eff = dem::HertzMindlin::effective_radius(R, net.radius.back());
  stiff::ContactSprings springs{law.normal_force(overlap, R_eff), law.normal_stiffness(overlap, R_eff),
                                law.tangential_stiffness(overlap, R_eff), Vec3::Zero(), false};
  for (std::int32_t p : ends) stiff::add_contact(net, p, static_cast<std::int32_t>(host), dem::Int3::Zero(), springs);
  const auto r = solve(net);
  ASSERT_EQ(r.floppy_modes.size(), 1u);
  EXPECT_EQ(r.floppy_modes[0].particle, static_cast<std::int32_t>(host));
  EXPECT_NEAR(std::abs(r.floppy_modes[0].axis.x()), 1.0, 1e-9);
  EXPECT_FALSE(r.floppy_modes[0].excited);
  EXPECT_TRUE(r.defined);
  EXPECT_LT(r.residual, 1e-10);
  // Minimum-norm solution of the untethered singular system, densely.
  const std::vector<std::uint8_t> active(net.n_particles(), 1);
  const auto dofs = stiff::make_dofs(active, true, 0);
  stiff::AssemblyOptions opt;
  opt.geometric = false;
  const auto as = stiff::assemble(net, dofs, opt);
  const Eigen::MatrixXd X = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(Eigen::MatrixXd(as.K)).solve(as.load);
  const Matrix6 A_pinv = as.stress_strain - as.stress_dofs * X;
  EXPECT_LT(rel(r.A, A_pinv), 1e-9);
}

// Stiffness contrast 1e6 between contacts: the backends agree with each other and with a
// dense solve.
TEST(HardCases, StiffnessContrastOfAMillion) {
  const auto law = glass(1.0);
  std::mt19937_64 rng(51);
  stiff::ContactNetwork net = stiff::network_from_state(disordered_fcc(3, d, R, 2e-4, 1e-3, law, rng), law);
  for (std::size_t c = 0; c < net.n_contacts(); c += 2) {
    net.normal_stiffness[c] *= 1e6;
    net.tangential_stiffness[c] *= 1e6;
  }
  const auto c = solve(net, false, stiff::Backend::cholmod);
  const auto u = solve(net, false, stiff::Backend::umfpack);
  const auto e = solve(net, false, stiff::Backend::eigen);
  std::printf("  contrast 1e6: rcond cholmod %.2e umfpack %.2e; residual %.2e\n", c.solver.rcond, u.solver.rcond, c.residual);
  const auto as = stiff::assemble(net, c.dofs, stiff::AssemblyOptions{false, {}, {}});
  const Eigen::MatrixXd X = Eigen::MatrixXd(as.K).ldlt().solve(as.load);
  const Matrix6 A_dense = as.stress_strain - as.stress_dofs * X;
  EXPECT_LT(rel(c.A, A_dense), 1e-8);
  EXPECT_LT(rel(u.A, A_dense), 1e-8);
  EXPECT_LT(rel(e.A, A_dense), 1e-8);
  EXPECT_LT(c.residual, 1e-8);
}

// A contact whose overlap vanishes (K_N ~ delta^1/2, f_N ~ delta^3/2 -> 0): the tensor tends
// continuously to that of the network without it, and the stiffness range is reported.
TEST(HardCases, VanishingOverlapIsContinuous) {
  const auto law = glass(1.0);
  std::mt19937_64 rng(52);
  const stiff::ContactNetwork net = stiff::network_from_state(disordered_fcc(3, d, R, 2e-4, 1e-3, law, rng), law);
  stiff::ContactNetwork without = net;
  const std::size_t c0 = 17;
  for (auto* v : {&without.normal_stiffness, &without.tangential_stiffness, &without.normal_force}) (*v)[c0] = 0;
  without.tangential_force[c0].setZero();
  double previous = INFINITY;
  for (double ratio : {1e-4, 1e-8, 1e-12}) {
    stiff::ContactNetwork weak = net;
    weak.normal_stiffness[c0] *= std::sqrt(ratio);
    weak.tangential_stiffness[c0] *= std::sqrt(ratio);
    weak.normal_force[c0] *= std::pow(ratio, 1.5);
    weak.tangential_force[c0] *= std::pow(ratio, 1.5);
    const auto r = solve(weak, true);
    EXPECT_TRUE(r.defined);
    const double e = rel(r.A, solve(without, true).A);
    EXPECT_LT(e, previous);
    previous = e;
    if (ratio == 1e-12) {
      bool warned = false;
      for (const auto& w : r.warnings) warned |= w.find("span") != std::string::npos;
      EXPECT_TRUE(warned);
    }
  }
  EXPECT_LT(previous, 1e-6);
}

}  // namespace
