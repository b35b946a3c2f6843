// Love–Weber stress and the observables of hand-built configurations.
#include <gtest/gtest.h>

#include "libdem/engine/engine.hpp"
#include "libdem/force/forces.hpp"
#include "libdem/engine/observables.hpp"
#include "tests/dem/small_states.hpp"

using namespace dem;

namespace {
const Material glass{29e9, 0.2, 2500};
}

TEST(Stress, TwoSpheresGiveTheDyadOfForceAndBranch) {
  const double R = 1e-4, delta = 3e-7;
  State s = two_spheres(glass, 0.0, R, delta);
  const HertzMindlin law = HertzMindlin::of(glass, 0.0);
  const double f = law.normal_force(delta, R / 2), r = 2 * R - delta;
  const double V = s.cell.volume();
  const Observables o = measure(s);
  // Compression along z: sigma_33 = -f r / V, tension positive; nothing else.
  EXPECT_NEAR(o.stress(2, 2), -f * r / V, 1e-12 * f * r / V);
  EXPECT_NEAR(o.stress(0, 0), 0.0, 1e-20);
  EXPECT_NEAR(o.pressure, f * r / (3 * V), 1e-12 * f * r / V);
  EXPECT_NEAR(o.q, f * r / V / 2.0, 1e-12 * f * r / V);  // q = -(s33 - s11)/2
  EXPECT_NEAR((contact_stress(s) - o.stress).norm(), 0.0, 1e-12 * f * r / V);
  EXPECT_EQ(o.n_contacts, 1);
  EXPECT_EQ(o.n_rattlers, 2);  // neither sphere has 4 contacts
  EXPECT_DOUBLE_EQ(o.coordination, 1.0);
  EXPECT_NEAR(o.fabric(2, 2), 1.0, 1e-15);
  EXPECT_NEAR(o.unbalanced_force_ratio, 1.0, 1e-12);  // each sphere feels the whole contact force
}

TEST(Stress, TangentialForceEntersSymmetrisedAndSplitsQ) {
  const double R = 1e-4, delta = 3e-7;
  State s = two_spheres(glass, 0.4, R, delta);
  const HertzMindlin law = HertzMindlin::of(glass, 0.4);
  std::vector<Vec3> u(2, Vec3::Zero()), theta(2, Vec3::Zero());
  u[1] = Vec3(1e-9, 0, 0);
  s = apply_increment(s, law, u, theta, Mat3::Zero());
  const Observables o = measure(s);
  const Vec3 F = s.pair_forces.force[0];
  const Vec3 l = s.pair_forces.distance[0] * s.pair_forces.normal[0];
  const Mat3 expected = -0.5 * (F * l.transpose() + l * F.transpose()) / s.cell.volume();
  EXPECT_NEAR((o.stress - expected).norm(), 0.0, 1e-12 * expected.norm());
  EXPECT_NEAR((o.stress - o.stress.transpose()).norm(), 0.0, 1e-20);
  EXPECT_NEAR(o.q, o.q_normal + o.q_tangential, 1e-12 * std::abs(o.q));
  EXPECT_GT(std::abs(o.stress_tangential(0, 2)), 0.0);
}

TEST(Stress, RattlersAreRemovedIteratively) {
  // A chain a-b-c: all have fewer than 4 contacts, so all are rattlers; with min_contacts = 2,
  // a and c go first (1 contact each), which leaves b with none.
  const double R = 1e-4;
  const Vec3 c(1e-3, 1e-3, 1e-3);
  State s = spheres_in_cell(glass, 0.0, R, 2e-3, {c, c + Vec3(0, 0, 1.999e-4), c + Vec3(0, 0, 3.998e-4)});
  const auto r2 = find_rattlers(s, 2);
  EXPECT_EQ(r2[0] + r2[1] + r2[2], 3);
  const auto r1 = find_rattlers(s, 1);
  EXPECT_EQ(r1[0] + r1[1] + r1[2], 0);
}
