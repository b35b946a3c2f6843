// The contact law against closed forms, and the force routine on two spheres.
#include <gtest/gtest.h>

#include <cmath>

#include "libdem/contact/contact_law.hpp"
#include "libdem/force/forces.hpp"
#include "tests/dem/small_states.hpp"

using namespace dem;

namespace {
const Material glass{29e9, 0.2, 2500};
}

TEST(ContactLaw, HertzForceAndTangentMatchClosedForm) {
  const HertzMindlin law = HertzMindlin::of(glass, 0.4);
  const double R = 1e-4, delta = 2e-7, R_eff = R / 2;
  const double E_star = 29e9 / 0.8, G_star = 29e9 / (2 * 1.8);
  const double a = std::sqrt(R_eff * delta);
  EXPECT_NEAR(law.normal_force(delta, R_eff), 4.0 / 3.0 * E_star * std::sqrt(R_eff) * std::pow(delta, 1.5),
              1e-12 * law.normal_force(delta, R_eff));
  EXPECT_NEAR(law.normal_stiffness(delta, R_eff), 2 * E_star * a, 1e-9);
  EXPECT_NEAR(law.tangential_stiffness(delta, R_eff), 8 * G_star * a, 1e-9);
  // K_N is the tangent: central difference of f_N, not the secant f_N / delta.
  const double h = 1e-12;
  const double fd = (law.normal_force(delta + h, R_eff) - law.normal_force(delta - h, R_eff)) / (2 * h);
  EXPECT_NEAR(fd / law.normal_stiffness(delta, R_eff), 1.0, 1e-6);
  EXPECT_NEAR(law.tangential_stiffness(delta, R_eff) / law.normal_stiffness(delta, R_eff),
              2 * (1 - 0.2) / (2 - 0.2), 1e-12);
}

TEST(ContactLaw, TangentialLoadingCapAndUnloading) {
  const HertzMindlin law = HertzMindlin::of(glass, 0.4);
  const Vec3 n(0, 0, 1);
  const double f_N = 0.03, K_T = 2e5;
  TangentialHistory h{Vec3::Zero(), n, false};
  const double step = 1e-9;
  bool sliding = false;
  // Elastic: f_T = -K_T * slip while below mu f_N.
  for (int k = 1; k <= 10; ++k) {
    h.force = tangential_update(law, h, n, 0, f_N, K_T, Vec3(step, 0, 0), sliding);
    ASSERT_FALSE(sliding);
    EXPECT_NEAR(h.force.x(), -K_T * step * k, 1e-15);
  }
  // Keep pushing: capped at mu f_N, sliding.
  for (int k = 0; k < 100; ++k) h.force = tangential_update(law, h, n, 0, f_N, K_T, Vec3(step, 0, 0), sliding);
  EXPECT_TRUE(sliding);
  EXPECT_NEAR(h.force.norm(), 0.4 * f_N, 1e-15);
  EXPECT_NEAR(h.force.x(), -0.4 * f_N, 1e-15);
  // Reverse: unloads elastically with the same stiffness, no longer sliding.
  const Vec3 before = h.force;
  h.force = tangential_update(law, h, n, 0, f_N, K_T, Vec3(-step, 0, 0), sliding);
  EXPECT_FALSE(sliding);
  EXPECT_NEAR(h.force.x() - before.x(), K_T * step, 1e-15);
  // The normal displacement never enters the tangential force.
  const Vec3 f0 = h.force;
  h.force = tangential_update(law, h, n, 0, f_N, K_T, Vec3(0, 0, 5 * step), sliding);
  EXPECT_NEAR((h.force - f0).norm(), 0.0, 1e-18);
}

TEST(ContactLaw, CarryTangentialIsARotation) {
  const Vec3 n_old = Vec3(0.3, -0.2, 1).normalized();
  Vec3 ft = Vec3(1, 2, 0.5);
  ft -= n_old * n_old.dot(ft);
  const Eigen::AngleAxisd Q(0.7, Vec3(1, 1, 0).normalized());
  const Vec3 n_new = Q * n_old;
  const Vec3 carried = carry_tangential(ft, n_old, n_new, 0.0);
  EXPECT_NEAR(carried.norm(), ft.norm(), 1e-14);
  EXPECT_NEAR(carried.dot(n_new), 0.0, 1e-14);
  // A twist of t rotates about n by t.
  const Vec3 twisted = carry_tangential(ft, n_old, n_old, 0.3);
  EXPECT_NEAR((twisted - Eigen::AngleAxisd(0.3, n_old) * ft).norm(), 0.0, 1e-14);
}

// Rotates a pair rigidly about its midpoint by `angle` about `axis` in one increment.
static State rotate_pair(const State& s, const HertzMindlin& law, const Vec3& axis, double angle) {
  std::vector<Vec3> u(2), theta(2, angle * axis);
  const Eigen::AngleAxisd Q(angle, axis);
  const Vec3 x0 = s.cell.H * s.particles.position[0], x1 = s.cell.H * s.particles.position[1];
  const Vec3 mid = 0.5 * (x0 + x1);
  u[0] = Q * (x0 - mid) + mid - x0;
  u[1] = Q * (x1 - mid) + mid - x1;
  return apply_increment(s, law, u, theta, Mat3::Zero());
}

// A rigid rotation of a contacting pair, carried out by the force routine, rotates the force and
// changes no magnitude: about an axis across the normal (frame turn) and along it (twist).
TEST(ContactLaw, RigidRotationOfAPairIsObjective) {
  const HertzMindlin law = HertzMindlin::of(glass, 0.4);
  State s = two_spheres(glass, 0.4, 1e-4, 2e-7);
  std::vector<Vec3> u(2, Vec3::Zero()), theta(2, Vec3::Zero());
  u[1] = Vec3(2e-9, 3e-9, 0);  // load the spring with a tangential shear
  s = apply_increment(s, law, u, theta, Mat3::Zero());
  const Vec3 F0 = s.pair_forces.force[0], n0 = s.pair_forces.normal[0];
  ASSERT_GT((F0 - F0.dot(n0) * n0).norm(), 1e-4 * F0.norm());
  for (const Vec3& axis : {Vec3(1, 0, 0), Vec3(n0)}) {
    // Small enough that the chord and the arc of the contact point agree to O(angle^3).
    const double angle = 1e-5;
    const State r = rotate_pair(s, law, axis, angle);
    const Vec3 F1 = r.pair_forces.force[0];
    EXPECT_NEAR(r.pair_forces.normal_force[0], s.pair_forces.normal_force[0], 1e-10 * F0.norm());
    EXPECT_NEAR(F1.norm(), F0.norm(), 1e-10 * F0.norm());
    // The change is ~1e-5 |F|; it must be the rotation's to better than 1e-9.
    EXPECT_NEAR((F1 - Eigen::AngleAxisd(angle, axis) * F0).norm(), 0.0, 1e-9 * F0.norm());
  }
  // A finite turn in many increments follows the rotation. Each increment's contact-point motion
  // is first order in the angle (as in every DEM code), which leaves ~1e-4 |F| here; a force that
  // were not carried with the frame would be off by |f_T| * 0.5 rad ~ 1e-2 |F|.
  State r = s;
  for (int k = 0; k < 500; ++k) r = rotate_pair(r, law, Vec3(1, 0, 0), 1e-3);
  const Vec3 F2 = r.pair_forces.force[0];
  EXPECT_NEAR(F2.norm(), F0.norm(), 5e-4 * F0.norm());
  EXPECT_NEAR((F2 - Eigen::AngleAxisd(0.5, Vec3(1, 0, 0)) * F0).norm(), 0.0, 5e-4 * F0.norm());
}
