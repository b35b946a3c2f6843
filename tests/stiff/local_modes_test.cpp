// Local floppy modes beyond a pure spin, in networks built in code: the rotation of a particle
// held by two contacts anywhere about the chord through them (the quick and reference
// checkpoints have such particles: 1 and 13), and a mode a sliding contact frees, whose
// excitation a non-symmetric K decides with its left null vector, not the right one; and, without
// friction, the free translation of a particle on coplanar contacts.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>

#include "libstiff/assembly/assembly.hpp"
#include "libstiff/network/floppy.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "tests/stiff/packings.hpp"

namespace {

using namespace stiff_test;
using stiff::Matrix6;

const double R = 1e-4;
const double d = 2 * R * (1 - 2e-3);
const double a = d * std::sqrt(2.0);
const Vec3 hole = a * (Vec3(1.5, 1, 1) + Vec3(0.25, 0.25, 0.25));  // octahedral hole: neighbours at +-a/2 e_k

double rel(const Matrix6& x, const Matrix6& y) { return (x - y).norm() / y.norm(); }

// An FCC lattice network with one more particle at `centre` touching the lattice spheres
// `touching` (by their positions relative to the hole) with overlap 2e-3 R.
struct Host {
  stiff::ContactNetwork net;
  std::int32_t host = -1;
  std::vector<std::int32_t> ends;
};
Host lattice_with_host(const dem::HertzMindlin& law, const Vec3& centre, const std::vector<Vec3>& touching,
                       const std::vector<stiff::ContactSprings>& springs_in, bool only_these = true) {
  Host h;
  h.net = stiff::network_from_state(fcc_lattice(3, d, R, law), law);
  const auto n_lattice = h.net.n_particles();
  for (const Vec3& t : touching) {
    for (std::size_t p = 0; p < n_lattice; ++p)
      if ((h.net.position[p] - (hole + t)).norm() < 1e-6 * R) h.ends.push_back(static_cast<std::int32_t>(p));
  }
  EXPECT_EQ(h.ends.size(), touching.size());
  const double overlap = 2e-3 * R;
  const double r_host = (h.net.position[h.ends[0]] - centre).norm() - R + overlap;
  // It touches exactly these lattice spheres (else the network built in code has only some contacts).
  for (std::size_t p = 0; only_these && p < n_lattice; ++p) {
    const bool end = std::find(h.ends.begin(), h.ends.end(), static_cast<std::int32_t>(p)) != h.ends.end();
    EXPECT_EQ((h.net.position[p] - centre).norm() < R + r_host, end) << p;
  }
  h.host = static_cast<std::int32_t>(n_lattice);
  h.net.position.push_back(centre);
  h.net.radius.push_back(r_host);
  h.net.id.push_back(h.host);
  for (std::size_t k = 0; k < h.ends.size(); ++k) stiff::add_contact(h.net, h.ends[k], h.host, dem::Int3::Zero(), springs_in[k]);
  return h;
}

stiff::ContactSprings springs(const dem::HertzMindlin& law, double r_host, const Vec3& f_T = Vec3::Zero(),
                              bool sliding = false) {
  const double overlap = 2e-3 * R, R_eff = dem::HertzMindlin::effective_radius(R, r_host);
  const double k_T = law.friction > 0 ? law.tangential_stiffness(overlap, R_eff) : 0.0;  // as network_from_state
  return {law.normal_force(overlap, R_eff), law.normal_stiffness(overlap, R_eff), k_T, f_T, sliding};
}

// A and the solution of the untethered singular system with a dense least-squares solve.
Matrix6 dense_A(const stiff::ContactNetwork& net, const std::vector<stiff::ContactState>& states) {
  const std::vector<std::uint8_t> active(net.n_particles(), 1);
  const auto dofs = stiff::make_dofs(active, true, 0);
  stiff::AssemblyOptions opt;
  opt.geometric = false;
  opt.contact_state = states;
  const auto as = stiff::assemble(net, dofs, opt);
  const Eigen::MatrixXd X = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(Eigen::MatrixXd(as.K)).solve(as.load);
  EXPECT_LT((Eigen::MatrixXd(as.K) * X - as.load).norm(), 1e-10 * as.load.norm());  // consistent
  return as.stress_strain - as.stress_dofs * X;
}

// A host off the hole's centre held by two lattice spheres at right angles (the chord mode).
Host chord_host(const dem::HertzMindlin& law, double& r_host) {
  const Vec3 centre = hole + 0.2 * R * Vec3(1, 1, 0) / std::sqrt(2.0);
  r_host = (hole + 0.5 * a * Vec3(1, 0, 0) - centre).norm() - R + 2e-3 * R;
  return lattice_with_host(law, centre, {0.5 * a * Vec3(1, 0, 0), 0.5 * a * Vec3(0, 1, 0)},
                           {springs(law, r_host), springs(law, r_host)});
}

// A host between two opposite lattice spheres along e1, the +e1 contact at the cap, f_T along e2.
Host sliding_host(const dem::HertzMindlin& law, double r_host) {
  const stiff::ContactSprings stick = springs(law, r_host);
  const stiff::ContactSprings slide = springs(law, r_host, law.friction * stick.normal_force * Vec3(0, 1, 0), true);
  return lattice_with_host(law, hole, {-0.5 * a * Vec3(1, 0, 0), 0.5 * a * Vec3(1, 0, 0)}, {stick, slide}, false);
}

// A sphere touching two lattice spheres at +a/2 e1 and +a/2 e2 of the hole (contact points 90
// degrees apart, seen from its centre about 70): its one free motion is the rotation about the
// chord through the two contact points, a spin with a translation of the centre. Before it was
// found, such a K went to the collective-singular path (tether on every unknown, UMFPACK, residual
// ~1e-8) instead of CHOLMOD.
TEST(LocalModes, RotationAboutTheChordOfAParticleHeldByTwoContacts) {
  const auto law = glass(1.0);
  double r_host = 0;
  Host h = chord_host(law, r_host);
  stiff::SolveOptions o;
  o.geometric = false;
  const auto r = stiff::static_solve(h.net, o);
  EXPECT_EQ(r.solver.backend, "cholmod");
  EXPECT_FALSE(r.singular);
  ASSERT_EQ(r.floppy_modes.size(), 1u);
  const stiff::FloppyMode& m = r.floppy_modes[0];
  EXPECT_EQ(m.particle, h.host);
  EXPECT_NEAR(m.axis.norm(), 1.0, 1e-12);
  EXPECT_GT(m.translation.norm(), 0.1 * r_host);  // not a spin about the centre
  // Both contact points stay still: u + theta x c = 0 at c = -(R_host - delta/2) n.
  for (std::size_t c = h.net.n_contacts() - 2; c < h.net.n_contacts(); ++c) {
    const Vec3 point = -h.net.arm(c, h.host) * h.net.normal[c];
    EXPECT_LT((m.translation + m.axis.cross(point)).norm(), 1e-9 * r_host) << c;
  }
  // The axis is the chord's direction.
  const Vec3 chord = (h.net.normal[h.net.n_contacts() - 1] - h.net.normal[h.net.n_contacts() - 2]).normalized();
  EXPECT_NEAR(std::abs(m.axis.dot(chord)), 1.0, 1e-9);
  EXPECT_FALSE(m.excited);
  EXPECT_LT(m.load_projection, 1e-12);
  EXPECT_TRUE(r.defined);
  EXPECT_LT(r.residual, 1e-10);
  EXPECT_LT(rel(r.A, dense_A(h.net, {})), 1e-9);
  std::printf("  chord mode: |u|/R_host = %.3f, rcond %.2e, residual %.2e\n", m.translation.norm() / r_host,
              r.solver.rcond, r.residual);
}

// The particle between two opposite contacts along e1 (hard_cases_test.cpp; a network built in
// code), the +e1 one at the cap with f_T along e2 and sliding in loading. Free: the spin about e1,
// and the rotation about e3 through the sticking contact point (it slips the sliding contact
// along s, which costs nothing). K is not symmetric, and this second mode's left null vector is
// not local: its torque balance allows the host no tangential force and the cone then allows it
// no change of normal force, so a strain that squeezes it along e1 has no static answer. The
// diagnosis must say so for that mode only: the tether of the spin carries no force, the other's
// does, and A is reported undetermined.
TEST(LocalModes, SlidingContactModeThatTheLoadExcites) {
  const auto law = glass(1.0);
  const double r_host = 0.5 * a - R + 2e-3 * R;
  Host h = sliding_host(law, r_host);
  ASSERT_EQ(h.net.friction, law.friction);
  stiff::SolveOptions o;
  o.geometric = false;
  o.contacts = stiff::ContactMode::sliding;
  o.direction = stiff::Direction::loading;
  const auto r = stiff::static_solve(h.net, o);
  EXPECT_EQ(r.n_sliding, 1u);
  EXPECT_EQ(r.solver.backend, "mumps");
  EXPECT_GT(r.asymmetry, 1e-3);
  ASSERT_EQ(r.floppy_modes.size(), 2u);
  int spins = 0, excited = 0;
  for (const auto& m : r.floppy_modes) {
    EXPECT_EQ(m.particle, h.host);
    const bool spin = std::abs(m.axis.x()) > 1 - 1e-9 && m.translation.norm() < 1e-9 * r_host;
    spins += spin;
    excited += m.excited;
    if (spin) EXPECT_LT(m.load_projection, 1e-12);
    else EXPECT_GT(m.load_projection, 1e-3);
    std::printf("  mode axis (%.3f %.3f %.3f), |u|/R_host %.3f: tether force %.2e\n", m.axis.x(), m.axis.y(), m.axis.z(),
                m.translation.norm() / r_host, m.load_projection);
  }
  EXPECT_EQ(spins, 1);
  EXPECT_EQ(excited, 1);
  EXPECT_FALSE(r.defined);
  EXPECT_GT(r.residual, 1e-6);  // the untethered system has no solution: measured 0.16
  bool warned = false;
  for (const auto& w : r.warnings) warned |= w.find("excites floppy modes") != std::string::npos;
  EXPECT_TRUE(warned);
  // With the contact sticking (frozen) only the spin is left, unexcited, and A is defined.
  o.contacts = stiff::ContactMode::frozen;
  const auto f = stiff::static_solve(h.net, o);
  ASSERT_EQ(f.floppy_modes.size(), 1u);
  EXPECT_FALSE(f.floppy_modes[0].excited);
  EXPECT_TRUE(f.defined);
  EXPECT_LT(f.residual, 1e-10);
}

// Without friction (translations only): a sphere in the hole held by the four lattice spheres of
// one plane (at +-a/2 e1, +-a/2 e2) can move along e3 for free. Found as a local translation
// mode; the load does not excite it (every contact force lies in the plane). With the prestress
// terms the turn of the compressive normal forces pushes it further (stiffness -4 f_N / r along
// e3: it buckles out of the plane): no mode, but K is not positive definite, CHOLMOD refuses it,
// and LU answers with the network reported unstable.
TEST(LocalModes, FrictionlessParticleOnCoplanarContactsTranslatesFreely) {
  const auto law = glass(0.0);
  const double r_host = 0.5 * a - R + 2e-3 * R;
  const stiff::ContactSprings s = springs(law, r_host);
  ASSERT_EQ(s.tangential_stiffness, 0.0);
  Host h = lattice_with_host(law, hole,
                             {0.5 * a * Vec3(1, 0, 0), -0.5 * a * Vec3(1, 0, 0), 0.5 * a * Vec3(0, 1, 0), -0.5 * a * Vec3(0, 1, 0)},
                             {s, s, s, s}, false);
  ASSERT_FALSE(h.net.rotations());
  stiff::SolveOptions o;
  o.geometric = false;
  const auto r = stiff::static_solve(h.net, o);
  EXPECT_EQ(r.solver.backend, "cholmod");
  EXPECT_FALSE(r.singular);
  ASSERT_EQ(r.floppy_modes.size(), 1u);
  EXPECT_EQ(r.floppy_modes[0].particle, h.host);
  EXPECT_EQ(r.floppy_modes[0].axis.norm(), 0.0);
  EXPECT_NEAR(std::abs(r.floppy_modes[0].translation.z()), 1.0, 1e-9);
  EXPECT_FALSE(r.floppy_modes[0].excited);
  EXPECT_TRUE(r.defined);
  EXPECT_LT(r.residual, 1e-10);
  o.geometric = true;
  const auto g = stiff::static_solve(h.net, o);
  EXPECT_TRUE(g.floppy_modes.empty());
  EXPECT_FALSE(g.singular);
  EXPECT_EQ(g.solver.backend, "mumps");
  bool unstable = false;
  for (const auto& w : g.warnings) unstable |= w.find("not positive definite") != std::string::npos;
  EXPECT_TRUE(unstable);
  EXPECT_TRUE(g.defined);
  EXPECT_LT(g.residual, 1e-10);
}

// The same local modes through the iterative backends: the same modes tethered, the same
// excitation verdicts (the tether forces are read against the residual the iteration leaves).
TEST(LocalModes, IterativeBackendsTetherAndDiagnoseAsTheDirectPath) {
  const auto law = glass(1.0);
  {
    double r_host = 0;
    Host h = chord_host(law, r_host);
    stiff::SolveOptions o;
    o.geometric = false;
    const auto direct = stiff::static_solve(h.net, o);
    for (double tol : {1e-4, 1e-10}) {
      o.backend = stiff::Backend::cg;
      o.iterative.tolerance = tol;
      const auto r = stiff::static_solve(h.net, o);
      ASSERT_EQ(r.floppy_modes.size(), 1u);
      EXPECT_FALSE(r.floppy_modes[0].excited) << tol;
      EXPECT_TRUE(r.defined) << tol;
      EXPECT_LT(rel(r.A, direct.A), 10 * tol) << tol;
    }
  }
  {
    Host h = sliding_host(law, 0.5 * a - R + 2e-3 * R);
    stiff::SolveOptions o;
    o.geometric = false;
    o.contacts = stiff::ContactMode::sliding;
    o.backend = stiff::Backend::bicgstab;
    o.iterative.tolerance = 1e-10;
    const auto r = stiff::static_solve(h.net, o);
    ASSERT_EQ(r.floppy_modes.size(), 2u);
    int excited = 0;
    for (const auto& m : r.floppy_modes) excited += m.excited;
    EXPECT_EQ(excited, 1);
    EXPECT_FALSE(r.defined);
  }
}

}  // namespace
