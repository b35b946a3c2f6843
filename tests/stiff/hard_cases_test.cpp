// docs/design.md "Numerical honesty": each hard case gives the right answer or a clear diagnostic.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>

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

// Two spheres of unequal radii in a skewed periodic cell, joined by all eight contacts of B with A's
// images, with friction: rolling on each other (theta_B ~ -theta_A R_A / R_B) is not an exact zero
// mode, as it is for equal radii, but one whose stiffness is the lever arms' differences, ~1e-6 of
// the contacts'. K is regular (no tether), the residual is round-off, yet A rests on those modes:
// the solve must say so. Equal radii (an exact zero mode, orthogonal to the load) stay defined.
stiff::ContactNetwork two_sphere_cell(double radius_a, double radius_b) {
  stiff::ContactNetwork net;
  const double a = 2 * R / 0.9;
  net.cell << 1.0, 0.03, -0.02, 0.01, 1.02, 0.04, 0.0, -0.03, 0.98;
  net.cell *= a;
  net.friction = 0.5;
  net.position = {Vec3::Zero(), net.cell * Vec3(0.5, 0.5, 0.5) + Vec3(0.004, -0.003, 0.002) * a};
  net.radius = {radius_a, radius_b};
  net.id = {0, 1};
  int k = 0;
  for (int s0 : {-1, 0})
    for (int s1 : {-1, 0})
      for (int s2 : {-1, 0}) {
        const stiff::Int3 shift(s0, s1, s2);
        const Vec3 n = (net.position[1] + net.cell * shift.cast<double>() - net.position[0]).normalized();
        stiff::ContactSprings sp;
        sp.normal_stiffness = 1e5 * (1 + 0.1 * k);
        sp.tangential_stiffness = 0.8 * sp.normal_stiffness;
        sp.normal_force = 1e-2 * (1 + 0.05 * k);
        sp.tangential_force = 0.2 * sp.normal_force * Vec3(1.0, 0.3 * k, -0.5).cross(n).normalized();
        stiff::add_contact(net, 0, 1, shift, sp);
        ++k;
      }
  return net;
}

double max_of(const std::array<double, 6>& v) { return *std::max_element(v.begin(), v.end()); }

bool warns(const stiff::StaticSolveResult& r, const std::string& words) {
  for (const auto& w : r.warnings)
    if (w.find(words) != std::string::npos) return true;
  return false;
}

TEST(HardCases, UnequalSpheresRollingOnEachOtherAreFlagged) {
  for (bool geometric : {false, true}) {
    SCOPED_TRACE(geometric);
    const auto equal = solve(two_sphere_cell(R, R), geometric);
    EXPECT_TRUE(equal.singular);  // the exact rolling modes are tethered
    EXPECT_TRUE(equal.defined);
    EXPECT_LT(max_of(equal.tether_share), 1e-9);
    EXPECT_LT(max_of(equal.soft_mode_share), 1e-6);
    const auto unequal = solve(two_sphere_cell(1.1 * R, 0.9 * R), geometric);
    std::printf("  geometric %d: soft-mode share equal radii %.2e, unequal %.2e; residual %.2e\n", geometric,
                max_of(equal.soft_mode_share), max_of(unequal.soft_mode_share), unequal.residual);
    EXPECT_FALSE(unequal.singular);
    EXPECT_LT(unequal.residual, 1e-10);
    EXPECT_GT(max_of(unequal.soft_mode_share), 0.1);
    EXPECT_FALSE(unequal.defined);
    EXPECT_TRUE(warns(unequal, "nearly floppy"));
  }
}

// A frictionless simple cubic lattice is floppy in shear (its planes slide) and rigid in
// compression. Jittered by 1e-5 of the spacing it is regular, K x = L is solved to 1e-7, yet A1111
// falls to 2 % of the lattice's: the compression now runs through the near-mechanisms. The solve
// must not call that defined, and the unjittered lattice (exactly floppy, the load in K's range)
// must stay defined.
TEST(HardCases, NearlyFloppyCollapseIsNotDefined) {
  const auto law = glass(0.0);
  const dem::State lattice = simple_cubic(4, d, R, law);
  const auto exact = solve(stiff::network_from_state(lattice, law));
  EXPECT_TRUE(exact.singular);
  EXPECT_TRUE(exact.defined);
  EXPECT_LT(max_of(exact.tether_share), 1e-6);
  dem::State jittered = lattice;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  for (auto& s : jittered.particles.position)
    for (int a = 0; a < 3; ++a) s[a] += 1e-5 * g(rng) / 4;  // reduced units: 1e-5 of the spacing
  const auto r = solve(stiff::network_from_state(jittered, law));
  std::printf("  A1111 jittered / lattice %.3e, residual %.2e, soft-mode share %.2e\n", r.A(0, 0) / exact.A(0, 0),
              r.residual, max_of(r.soft_mode_share));
  EXPECT_LT(r.A(0, 0), 0.1 * exact.A(0, 0));
  EXPECT_LT(r.residual, 1e-6);  // what alone called this A defined
  EXPECT_FALSE(r.defined);
  EXPECT_TRUE(warns(r, "nearly floppy"));
}

// A network with absurd numbers in code (no reader to refuse them): a NaN stiffness is refused by
// name (before, it solved to A = A_affine, "defined"); a stiffness of 1e200 N/m is never defined.
TEST(HardCases, NonFiniteOrAbsurdNetworkIsRefusedOrNotDefined) {
  const auto law = glass(1.0);
  const stiff::ContactNetwork net = stiff::network_from_state(fcc_lattice(3, d, R, law), law);
  stiff::ContactNetwork nan = net;
  nan.normal_stiffness[3] = NAN;
  try {
    solve(nan, true);
    ADD_FAILURE() << "a NaN stiffness was solved";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("contact 3 has normal_stiffness nan"), std::string::npos) << e.what();
  }
  stiff::ContactNetwork huge = net;
  huge.normal_stiffness[3] = 1e200;
  EXPECT_FALSE(solve(huge, true).defined);
}

}  // namespace
