// The network read back from a libdem checkpoint is the network of the state that was written,
// and solving either gives the same A.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "libdem/io/checkpoint.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "tests/stiff/packings.hpp"

namespace {

using namespace stiff_test;

TEST(CheckpointNetwork, ReadBackEqualsTheStateAndSolvesTheSame) {
  const double R = 1e-4;
  const auto law = glass(0.4);
  std::mt19937_64 rng(61);
  dem::State s = disordered_fcc(3, 2 * R * (1 - 2e-3), R, 2e-4, 1e-3, law, rng);
  s = with_tangential_history(s, law, 6e-4 * R, rng);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("stiff_checkpoint_" + std::to_string(::getpid()) + ".h5")).string();
  dem::CheckpointMeta meta;
  meta.label = "stiff-test";
  meta.material = dem::Material{};
  dem::write_checkpoint(path, s, dem::Observables{}, meta);
  const stiff::ContactNetwork a = stiff::network_from_state(s, law);
  const stiff::ContactNetwork b = stiff::read_network(path);
  // At another mu: the checkpoint's metadata, the law and the network's cap at that mu, the
  // stored forces and flags unchanged.
  const stiff::CheckpointNetwork at1 = stiff::read_checkpoint_network(path, 1.0);
  std::filesystem::remove(path);
  EXPECT_EQ(at1.checkpoint.meta.label, "stiff-test");
  EXPECT_EQ(at1.checkpoint.state.friction, 0.4);
  EXPECT_EQ(at1.law.friction, 1.0);
  EXPECT_EQ(at1.network.friction, 1.0);
  EXPECT_EQ(at1.law.effective_modulus, dem::HertzMindlin::of(meta.material, 1.0).effective_modulus);
  ASSERT_EQ(at1.network.n_contacts(), a.n_contacts());
  for (std::size_t c = 0; c < a.n_contacts(); ++c) {
    EXPECT_EQ(a.sliding[c], at1.network.sliding[c]);
    EXPECT_EQ((a.tangential_force[c] - at1.network.tangential_force[c]).norm(), 0.0);
  }
  ASSERT_EQ(a.n_contacts(), b.n_contacts());
  EXPECT_EQ(b.friction, 0.4);
  for (std::size_t c = 0; c < a.n_contacts(); ++c) {
    EXPECT_EQ(a.first[c], b.first[c]);
    EXPECT_EQ(a.sliding[c], b.sliding[c]);
    EXPECT_EQ((a.branch[c] - b.branch[c]).norm(), 0.0);
    EXPECT_EQ((a.tangential_force[c] - b.tangential_force[c]).norm(), 0.0);
  }
  stiff::SolveOptions o;
  o.contacts = stiff::ContactMode::sliding;
  EXPECT_EQ((stiff::static_solve(a, o).A - stiff::static_solve(b, o).A).norm(), 0.0);
}

TEST(CheckpointNetwork, MissingFileIsAnErrorNamingIt) {
  try {
    stiff::read_network("/nonexistent/stiff.h5");
    FAIL() << "no exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/stiff.h5"), std::string::npos) << e.what();
  }
}

TEST(CapTolerance, MarksContactsJustBelowTheCapAndKeepsFlags) {
  // Three contacts along x with |f_T| = 0.4 f_N (flagged), (1 - 1e-4) 0.4 f_N and 0.5 * 0.4 f_N.
  stiff::ContactNetwork net;
  net.friction = 0.4;
  const double R = 1e-4;
  net.cell = 10 * R * stiff::Mat3::Identity();
  for (int p = 0; p < 4; ++p) {
    net.position.push_back(stiff::Vec3(p * 1.99 * R, 5 * R, 5 * R));
    net.radius.push_back(R);
    net.id.push_back(p);
  }
  const double ratios[3] = {1.0, 1.0 - 1e-4, 0.5};
  for (int c = 0; c < 3; ++c) {
    stiff::ContactSprings s;
    s.normal_force = 1.0;
    s.normal_stiffness = 1e6;
    s.tangential_stiffness = 1e6;
    s.tangential_force = stiff::Vec3(0, ratios[c] * 0.4, 0);
    s.sliding = c == 0;
    stiff::add_contact(net, c, c + 1, stiff::Int3::Zero(), s);
  }
  stiff::ContactNetwork raw = net;
  const auto none = stiff::mark_sliding_at_cap(raw, 0.0);
  EXPECT_EQ(none.flagged, 1u);
  EXPECT_EQ(none.marked, 1u);
  stiff::ContactNetwork tight = net;
  EXPECT_EQ(stiff::mark_sliding_at_cap(tight, 1e-6).marked, 1u);
  stiff::ContactNetwork loose = net;
  const auto count = stiff::mark_sliding_at_cap(loose, 1e-3);
  EXPECT_EQ(count.flagged, 1u);
  EXPECT_EQ(count.marked, 2u);
  EXPECT_EQ(loose.sliding[1], 1);
  EXPECT_EQ(loose.sliding[2], 0);
  EXPECT_THROW(stiff::mark_sliding_at_cap(loose, -1.0), std::invalid_argument);
}

}  // namespace

// Frozen means every contact sticks, also for a frictionless state: linearised with friction,
// its contacts carry no tangential force but get the Mindlin K_T (not the central-force K_T = 0),
// and the solve then has rotational unknowns.
TEST(CheckpointNetwork, AFrictionlessStateFrozenSticksWithTheMindlinStiffness) {
  const double R = 1e-4;
  std::mt19937_64 rng(62);
  const dem::State s = disordered_fcc(3, 2 * R * (1 - 2e-3), R, 2e-4, 1e-3, glass(0.0), rng);
  ASSERT_EQ(s.friction, 0.0);
  ASSERT_TRUE(s.history.tangential_force.empty());
  const stiff::ContactNetwork central = stiff::network_from_state(s, glass(0.0));
  const stiff::ContactNetwork sticking = stiff::network_from_state(s, glass(1.0));
  ASSERT_GT(sticking.n_contacts(), 0u);
  ASSERT_EQ(sticking.n_contacts(), central.n_contacts());
  for (std::size_t c = 0; c < sticking.n_contacts(); ++c) {
    EXPECT_EQ(central.tangential_stiffness[c], 0.0);
    EXPECT_DOUBLE_EQ(sticking.tangential_stiffness[c],
                     glass(1.0).tangential_stiffness(sticking.overlap[c], dem::HertzMindlin::effective_radius(
                         sticking.radius[sticking.first[c]], sticking.radius[sticking.second[c]])));
    EXPECT_EQ(sticking.tangential_force[c].norm(), 0.0);
    EXPECT_EQ(sticking.sliding[c], 0);
  }
  EXPECT_FALSE(central.rotations());
  EXPECT_TRUE(sticking.rotations());
  stiff::SolveOptions o;
  const double G_central = stiff::shear_modulus(stiff::static_solve(central, o).A);
  const double G_sticking = stiff::shear_modulus(stiff::static_solve(sticking, o).A);
  EXPECT_GT(G_sticking, 1.2 * G_central);  // tangential springs stiffen shear
}
