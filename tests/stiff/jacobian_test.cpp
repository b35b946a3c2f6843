// Every block of the assembled stiffness, load and stress sensitivities against finite
// differences of libdem's own residual (dem::apply_increment) — docs/design.md "One contact law,
// two uses".
#include <gtest/gtest.h>

#include <cmath>

#include "libstiff/assembly/assembly.hpp"
#include "libstiff/network/network.hpp"
#include "tests/stiff/fd_harness.hpp"

namespace {

using namespace stiff_test;
using stiff::ContactState;

const double R = 1e-4;

// A sheared, stretched cell, so that nothing relies on a cubic box.
Mat3 skew_cell(double L) {
  Mat3 H;
  H << 1.0, 0.1, 0.05, 0.0, 1.1, 0.1, 0.0, 0.0, 0.95;
  return L * H;
}

// A sphere at the cell's corner (so some branches cross the periodic boundary) touching four
// others with overlaps of about 1% of R: large enough that the prestress terms are a few
// percent of the material ones and the differences resolve them.
dem::State star_cluster(const dem::HertzMindlin& law) {
  const Vec3 dirs[4] = {Vec3(1, 0, 0), Vec3(-0.5, 0.8, 0.1), Vec3(-0.3, -0.5, 0.8), Vec3(0.1, -0.6, -0.75)};
  const double radii[5] = {R, 1.1 * R, 0.9 * R, 1.05 * R, 0.95 * R};
  std::vector<Vec3> x{Vec3(1e-6, 2e-6, -1e-6)};
  std::vector<double> r{radii[0]};
  for (int k = 0; k < 4; ++k) {
    const double overlap = (0.008 + 0.003 * k) * R;
    x.push_back(x[0] + (radii[0] + radii[k + 1] - overlap) * dirs[k].normalized());
    r.push_back(radii[k + 1]);
  }
  return make_state(skew_cell(12 * R), x, r, law);
}

dem::State two_spheres(const dem::HertzMindlin& law) {
  const Vec3 dir = Vec3(0.3, -0.2, 0.9).normalized();
  const double Rj = 1.3 * R;
  return make_state(skew_cell(12 * R), {Vec3(2e-5, 3e-5, 1e-5), Vec3(2e-5, 3e-5, 1e-5) + (R + Rj - 0.01 * R) * dir},
                    {R, Rj}, law);
}

// Smallest |overlap| among listed pairs: the differences must not cross a contact's opening.
double min_gap(const dem::State& s) {
  double m = 1e300;
  for (double o : s.pair_forces.overlap) m = std::min(m, std::abs(o));
  return m;
}

FdOptions central_steps() {
  FdOptions o;
  o.translation_step = 2e-7 * R;
  o.rotation_step = 2e-7;
  o.strain_step = 2e-7;
  return o;
}

stiff::Assembly assemble_all(const stiff::ContactNetwork& net, bool geometric,
                             std::vector<ContactState> states = {}) {
  const std::vector<std::uint8_t> active(net.n_particles(), 1);
  stiff::AssemblyOptions opt;
  opt.geometric = geometric;
  opt.contact_state = std::move(states);
  return stiff::assemble(net, stiff::make_dofs(active, net.rotations(), -1), opt);
}

// Each block agrees with the differences to `tol` relative to the block's size; and the
// prestress terms are resolved: without them the force/translation block is off by far more.
void expect_blocks_match(const dem::State& base, const dem::HertzMindlin& law_fd, const stiff::ContactNetwork& net,
                         const FdOptions& steps, double tol, std::vector<ContactState> states = {}) {
  ASSERT_GT(min_gap(base), 1e4 * steps.translation_step);
  const bool rot = net.rotations();
  const FdJacobian fd = finite_difference_jacobian(base, law_fd, rot, steps);
  const auto with = compare_blocks(fd, assemble_all(net, true, states), rot, net.n_particles());
  const auto without = compare_blocks(fd, assemble_all(net, false, states), rot, net.n_particles());
  double global_scale = 0;
  for (const auto& b : with) global_scale = std::max(global_scale, b.scale);
  for (std::size_t k = 0; k < with.size(); ++k) {
    const auto& b = with[k];
    SCOPED_TRACE(b.name);
    ::testing::Test::RecordProperty(b.name, std::to_string(b.scale > 0 ? b.error / b.scale : b.error));
    std::printf("  %-22s relative error %.2e (scale %.3e; without prestress terms %.2e)\n", b.name.c_str(),
                b.scale > 0 ? b.error / b.scale : 0.0, b.scale, b.scale > 0 ? without[k].error / b.scale : 0.0);
    EXPECT_LE(b.error, tol * b.scale + 1e-13 * global_scale);
  }
  // The prestress terms are O(overlap / R) of the material ones: the check must see them.
  EXPECT_GT(without[0].error, 100 * with[0].error);
  bool any_sliding = false;
  for (auto st : states) any_sliding |= st == ContactState::sliding;
  if (any_sliding) {
    // The elastic tangent must not pass for the sliding one.
    const auto sticking = compare_blocks(fd, assemble_all(net, true), rot, net.n_particles());
    EXPECT_GT(sticking[0].error, 1e-3 * sticking[0].scale);
  }
  std::size_t n_tested = 0;
  for (auto t : fd.tested) n_tested += t;
  EXPECT_EQ(n_tested, fd.tested.size()) << "columns the one-sided differences could not take";
}

TEST(Jacobian, TwoSpheresFrictionlessTranslationsOnly) {
  const auto law = glass(0.0);
  const dem::State s = two_spheres(law);
  const auto net = stiff::network_from_state(s, law);
  ASSERT_EQ(net.n_contacts(), 1u);
  ASSERT_FALSE(net.rotations());
  expect_blocks_match(s, law, net, central_steps(), 1e-7);
}

TEST(Jacobian, TwoSpheresStickingWithStoredTangentialForce) {
  // Huge friction for the differences: no contact reaches the cap, the frozen tangent is exact.
  const auto law = glass(10.0);
  std::mt19937_64 rng(3);
  const dem::State s = with_tangential_history(two_spheres(law), law, 2e-3 * R, rng);
  const auto net = stiff::network_from_state(s, law);
  ASSERT_EQ(net.n_contacts(), 1u);
  ASSERT_GT(net.tangential_force[0].norm(), 0.05 * net.normal_force[0]);
  expect_blocks_match(s, law, net, central_steps(), 1e-7);
}

TEST(Jacobian, StarClusterAcrossThePeriodicBoundary) {
  const auto law = glass(10.0);
  std::mt19937_64 rng(5);
  const dem::State s = with_tangential_history(star_cluster(law), law, 2e-3 * R, rng);
  const auto net = stiff::network_from_state(s, law);
  ASSERT_EQ(net.n_contacts(), 4u);
  bool crosses = false;
  for (const auto& sh : net.shift) crosses |= !sh.isZero();
  ASSERT_TRUE(crosses);
  expect_blocks_match(s, law, net, central_steps(), 1e-7);
}

TEST(Jacobian, DisorderedFccFrozen) {
  const auto law = glass(10.0);
  std::mt19937_64 rng(7);
  const dem::State lattice = disordered_fcc(3, 2 * R * (1 - 0.01), R, 2e-3, 2e-3, law, rng);
  const dem::State s = with_tangential_history(lattice, law, 1e-3 * R, rng);
  const auto net = stiff::network_from_state(s, law);
  ASSERT_EQ(net.n_contacts(), 6 * net.n_particles());
  expect_blocks_match(s, law, net, central_steps(), 1e-6);
}

TEST(Jacobian, DisorderedFccFrictionless) {
  const auto law = glass(0.0);
  std::mt19937_64 rng(8);
  const dem::State s = disordered_fcc(3, 2 * R * (1 - 0.01), R, 2e-3, 2e-3, law, rng);
  const auto net = stiff::network_from_state(s, law);
  ASSERT_FALSE(net.rotations());
  expect_blocks_match(s, law, net, central_steps(), 1e-6);
}

// Puts contact k of the pair list exactly at the Coulomb cap, slip direction `dir` (projected).
void put_at_cap(dem::State& s, std::size_t k, const Vec3& dir) {
  const Vec3 n = s.pair_forces.normal[k];
  const Vec3 t = (dir - n * n.dot(dir)).normalized();
  s.history.tangential_force[k] = s.friction * s.pair_forces.normal_force[k] * t;
  s.history.normal[k] = n;
  s.history.sliding[k] = 1;
}

std::vector<ContactState> states_of(const stiff::ContactNetwork& net) {
  std::vector<ContactState> st(net.n_contacts(), ContactState::sticking);
  for (std::size_t c = 0; c < net.n_contacts(); ++c)
    if (net.sliding[c]) st[c] = ContactState::sliding;
  return st;
}

FdOptions one_sided_steps() {
  FdOptions o = central_steps();
  o.one_sided = true;
  return o;
}

TEST(Jacobian, TwoSpheresSlidingInLoading) {
  const auto law = glass(0.4);
  dem::State s = two_spheres(law);
  put_at_cap(s, 0, Vec3(1, 1, 0));
  const auto net = stiff::network_from_state(s, law);
  ASSERT_EQ(net.sliding[0], 1);
  expect_blocks_match(s, law, net, one_sided_steps(), 1e-6, states_of(net));
}

TEST(Jacobian, StarClusterOneContactSliding) {
  const auto law = glass(0.4);
  std::mt19937_64 rng(11);
  dem::State s = with_tangential_history(star_cluster(law), law, 2e-4 * R, rng);
  for (auto f : s.history.sliding) ASSERT_EQ(f, 0);
  put_at_cap(s, 2, Vec3(0.2, 1, -0.4));
  const auto net = stiff::network_from_state(s, law);
  expect_blocks_match(s, law, net, one_sided_steps(), 1e-6, states_of(net));
}

TEST(Jacobian, StarClusterAtTheCapUnloadsElastically) {
  // Unloading: the contact at the cap sticks, and the elastic tangent is the derivative along
  // every direction that takes its force back inside the cone.
  const auto law = glass(0.4);
  std::mt19937_64 rng(13);
  dem::State s = with_tangential_history(star_cluster(law), law, 2e-4 * R, rng);
  put_at_cap(s, 1, Vec3(1, 0.3, 0.2));
  const auto net = stiff::network_from_state(s, law);
  FdOptions steps = one_sided_steps();
  steps.expected_sliding.assign(s.pairs.size(), 0);
  // Columns that push the contact outward cannot be taken on the sticking branch; the ones that
  // can must match the elastic tangent.
  const FdJacobian fd = finite_difference_jacobian(s, law, true, steps);
  const std::vector<std::uint8_t> active(net.n_particles(), 1);
  stiff::AssemblyOptions opt;
  const auto as = stiff::assemble(net, stiff::make_dofs(active, true, -1), opt);
  const auto blocks = compare_blocks(fd, as, true, net.n_particles());
  std::size_t tested = 0;
  for (auto t : fd.tested) tested += t;
  EXPECT_GT(tested, fd.tested.size() / 3);
  for (const auto& b : blocks) {
    SCOPED_TRACE(b.name);
    EXPECT_LE(b.error, 1e-6 * b.scale + 1e-20);
  }
}

}  // namespace
