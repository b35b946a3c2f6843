// Packings made by libdem's own engine in the test: an isotropic random packing, a
// near-isostatic one at low pressure, and one with contacts exactly at the Coulomb limit after
// axial compression. Measured values are printed; the tolerances are a few times them.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "libdem/protocol/stages.hpp"
#include "libstiff/assembly/assembly.hpp"
#include "libstiff/assembly/contact_jacobian.hpp"
#include "libstiff/network/floppy.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/network/rattlers.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "libstiff/tensor/voigt.hpp"
#include "tests/dem/small_scene.hpp"
#include "tests/stiff/packings.hpp"

namespace {

using stiff_test::scene_text;

using stiff::Matrix6;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr double reference_pressure = 976e3;  // Pa, the reference study's

// The same, with a frictionless compress stage to `low` inserted before the relax stage: jammed
// at `pressure`, then unloaded (fast: reaching a low pressure from a gas takes ~10x more steps).
std::string unloaded_scene_text(int count, double pressure, double low, double friction, double ufr_compress,
                                double ufr_relax) {
  std::string t = scene_text(count, pressure, friction, ufr_compress, ufr_relax);
  t.insert(t.find("[[stage]]\nkind = \"relax\""),
           "[[stage]]\nkind = \"compress\"\npressure = " + std::to_string(low) +
               "\nfriction = 0.0\nmax_inertial_number = 1e-2\nunbalanced_force_ratio = " + std::to_string(ufr_compress) +
               "\npressure_tolerance = 1e-3\n");
  return t;
}

// Distance of A from its isotropic projection 3B J + 2G K (the closest isotropic tensor),
// relative, in the norm of the 81 components.
double isotropy_distance(const Matrix6& A) {
  const double B = stiff::bulk_modulus(A), G = stiff::shear_modulus(A), lambda = B - 2.0 * G / 3.0;
  Matrix6 iso = Matrix6::Zero();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) iso(a, b) = lambda;
    iso(a, a) += 2 * G;
    iso(a + 3, a + 3) = G;
  }
  return stiff::frobenius_norm(A - iso) / stiff::frobenius_norm(A);
}

double rel(const Matrix6& a, const Matrix6& b) { return stiff::frobenius_norm(a - b) / stiff::frobenius_norm(b); }

stiff::StaticSolveResult solve(const stiff::ContactNetwork& net, bool geometric, stiff::Backend b,
                               stiff::ContactMode mode = stiff::ContactMode::frozen, bool consistent = false) {
  stiff::SolveOptions o;
  o.geometric = geometric;
  o.backend = b;
  o.contacts = mode;
  o.consistent = consistent;
  return stiff::static_solve(net, o);
}

void print(const char* what, const stiff::StaticSolveResult& r) {
  std::printf("  %s: %s %s; %zu rattlers, %zu active contacts, %zu unknowns, %zu floppy, singular %d, defined %d,"
              " rcond %.2e, residual %.2e, ufr %.2e, %.2f s\n",
              what, r.solver.backend.c_str(), r.solver.method.c_str(), r.n_rattlers, r.n_active_contacts, r.n_unknowns,
              r.floppy_modes.size(), r.singular, r.defined, r.solver.rcond, r.residual, r.unbalanced_force_ratio,
              r.timings.total);
  std::printf("    B %.4e Pa (Reuss %.4e, Voigt %.4e), G %.4e (Voigt %.4e); isotropy distance %.2e, "
              "major-symmetry defect %.2e\n",
              stiff::bulk_modulus(r.A), r.bulk_reuss, stiff::bulk_modulus(r.A_affine), stiff::shear_modulus(r.A),
              stiff::shear_modulus(r.A_affine), isotropy_distance(r.A), stiff::major_symmetry_defect(r.A));
  for (const auto& w : r.warnings) std::printf("    warning: %s\n", w.c_str());
}

// The diagnostics agree with each other: no mode is called excited while the untethered system
// is solved to round-off, and `defined` follows from both.
void expect_coherent_diagnostics(const stiff::StaticSolveResult& r) {
  bool excited = false;
  for (const auto& m : r.floppy_modes) {
    EXPECT_EQ(m.excited, m.load_projection > 1e-9);
    excited |= m.excited;
  }
  if (r.residual < 1e-10) EXPECT_FALSE(excited) << "a mode is reported excited but K x = L is solved to " << r.residual;
  EXPECT_EQ(r.defined, !excited && r.residual <= 1e-6);
  EXPECT_TRUE(r.A.allFinite());
}

// Love–Weber stress over the pairs of the state's pair list that are contacts the solve keeps:
// rattlers and their contacts are not part of A (a rattler's contact still carries a little force
// in the DEM, and differentiating it would put ~1e-4 of A from ~20 feeble contacts into the
// comparison).
Eigen::Matrix<double, 6, 1> kept_stress(const dem::State& s, const std::vector<std::uint8_t>& kept_pair) {
  stiff::Mat3 sigma = stiff::Mat3::Zero();
  const dem::Particles& p = s.particles;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    if (!kept_pair[k] || s.pair_forces.overlap[k] <= 0.0) continue;
    const stiff::Vec3 l = s.cell.H * (p.position[s.pairs.second[k]] + s.pairs.shift[k].cast<double>() -
                                      p.position[s.pairs.first[k]]);
    sigma -= s.pair_forces.force[k] * l.transpose();
  }
  sigma /= std::abs(s.cell.H.determinant());
  return stiff::voigt_of_symmetric_part(sigma);
}

// Stress rate of libdem's force routine (apply_increment, friction `mu_fd`) along the solved
// increment of column m: central, or one-sided second order.
Eigen::Matrix<double, 6, 1> stress_rate(const dem::State& base, dem::HertzMindlin law, const stiff::StaticSolveResult& r,
                                        const stiff::ContactNetwork& net, int m, double h, bool one_sided,
                                        double mu_fd) {
  law.friction = mu_fd;
  // Pairs that are the network's contacts (network_from_state takes touching pairs in order).
  const stiff::RattlerRemoval rattlers = stiff::remove_rattlers(net);
  std::vector<std::uint8_t> kept(base.pairs.size(), 0);
  std::size_t c = 0;
  for (std::size_t k = 0; k < base.pairs.size(); ++k) {
    const dem::Particles& p = base.particles;
    const stiff::Vec3 l = base.cell.H * (p.position[base.pairs.second[k]] + base.pairs.shift[k].cast<double>() -
                                         p.position[base.pairs.first[k]]);
    if (p.radius[base.pairs.first[k]] + p.radius[base.pairs.second[k]] - l.norm() > 0) kept[k] = rattlers.active_contact[c++];
  }
  EXPECT_EQ(c, net.n_contacts());
  const int per = r.rotations ? 6 : 3;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(per * static_cast<Eigen::Index>(base.particles.size()));
  for (std::size_t p = 0; p < base.particles.size(); ++p) {
    if (r.dofs.translation[p] >= 0) q.segment<3>(per * p) = r.fluctuations.col(m).segment<3>(r.dofs.translation[p]);
    if (r.rotations && r.dofs.rotation[p] >= 0)
      q.segment<3>(per * p + 3) = r.fluctuations.col(m).segment<3>(r.dofs.rotation[p]);
  }
  auto stress_at = [&](double t) {
    return kept_stress(stiff_test::increment(base, law, t * q, r.rotations, t * stiff::unit_strain(m)), kept);
  };
  if (one_sided) return (-3 * stress_at(0) + 4 * stress_at(h) - stress_at(2 * h)) / (2 * h);
  return (stress_at(h) - stress_at(-h)) / (2 * h);
}

// ---------------------------------------------------------------------------------------------
// Isotropic random packing: 1,000 spheres compressed frictionless to 976 kPa, relaxed at mu = 0.4.

TEST(LibdemPackings, IsotropicRandomPacking) {
  dem::Engine e = stiff_test::run_scene_text(scene_text(1000, reference_pressure, 0.4, 1e-2, 1e-4));
  const stiff::ContactNetwork net = stiff::network_from_state(e.state(), e.law());
  ASSERT_EQ(net.friction, 0.4);

  const auto c = solve(net, false, stiff::Backend::cholmod);
  print("frozen, geometric off, CHOLMOD", c);
  EXPECT_EQ(c.solver.backend, "cholmod");
  EXPECT_LT(c.unbalanced_force_ratio, 1e-4);
  EXPECT_NEAR(c.pressure / reference_pressure, 1.0, 2e-3);
  EXPECT_FALSE(c.singular);
  EXPECT_TRUE(c.defined);
  EXPECT_LT(c.residual, 1e-10);  // measured 3e-15
  EXPECT_GT(c.solver.rcond, 1e-8);
  expect_coherent_diagnostics(c);
  // Isotropic within a few percent: measured 2.0e-2 (1,000 spheres: ~3,000 contacts).
  EXPECT_LT(isotropy_distance(c.A), 5e-2);
  const double B = stiff::bulk_modulus(c.A), G = stiff::shear_modulus(c.A);
  EXPECT_LE(c.bulk_reuss, B);  // measured 3.78e8 <= 4.38e8 <= 4.56e8
  EXPECT_LE(B, stiff::bulk_modulus(c.A_affine));
  EXPECT_LT(G, stiff::shear_modulus(c.A_affine));  // measured 4.62e8 < 6.38e8
  EXPECT_GT(rel(c.A_affine, c.A), 1e-2);           // the relaxation is far from affine
  EXPECT_LT(stiff::major_symmetry_defect(c.A), 1e-10);  // measured 5e-17

  // The three backends on the same symmetric K.
  const auto u = solve(net, false, stiff::Backend::umfpack);
  const auto g = solve(net, false, stiff::Backend::eigen);
  std::printf("  UMFPACK vs CHOLMOD %.2e, Eigen vs CHOLMOD %.2e\n", rel(u.A, c.A), rel(g.A, c.A));
  EXPECT_EQ(u.solver.backend, "umfpack");
  EXPECT_EQ(g.solver.backend, "eigen");
  EXPECT_LT(rel(u.A, c.A), 1e-10);
  EXPECT_LT(rel(g.A, c.A), 1e-10);
  EXPECT_LT(u.residual, 1e-10);
  EXPECT_LT(g.residual, 1e-10);

  // The default, prestress terms on: K is not symmetric (UMFPACK); the tensor moves by ~p/B.
  const auto d = solve(net, true, stiff::Backend::automatic);
  print("frozen, geometric on (default)", d);
  EXPECT_EQ(d.solver.backend, "mumps");
  EXPECT_LT(d.residual, 1e-10);
  expect_coherent_diagnostics(d);
  EXPECT_LT(isotropy_distance(d.A), 5e-2);
  EXPECT_LT(rel(d.A, c.A), 1e-2);  // measured 2e-3, p/B = 2.2e-3
  // The tangent of libdem's own force routine: central differences of apply_increment along
  // each solved increment (mu raised to 10 in the differences, so that no contact slides: frozen
  // is the elastic tangent), over the contacts the solve keeps.
  double worst = 0;
  for (int m = 0; m < 6; ++m)
    worst = std::max(worst, (stress_rate(e.state(), e.law(), d, net, m, 1e-8, false, 10.0) - d.A.col(m)).norm() / d.A.norm());
  std::printf("  max_m |A e_m - central FD of apply_increment| / |A| = %.2e\n", worst);
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(stiff::major_symmetry_defect(d.A), 1e-7);  // measured 3e-5
  EXPECT_LT(stiff::major_symmetry_defect(d.A), 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Near-isostatic: frictionless, jammed at 976 kPa and unloaded to 1 kPa. About one contact more
// than unknowns: K is nearly singular in shear, G << B, and B nearly attains the Reuss bound
// (in an isostatic network statics alone fixes the contact forces). The solve must still be
// exact, or say why not.

TEST(LibdemPackings, NearIsostaticAtLowPressure) {
  const double p = 1e3;
  dem::Engine e = stiff_test::run_scene_text(unloaded_scene_text(300, reference_pressure, p, 0.0, 1e-2, 1e-4));
  const stiff::ContactNetwork net = stiff::network_from_state(e.state(), e.law());
  ASSERT_FALSE(net.rotations());

  const auto r = solve(net, false, stiff::Backend::automatic);
  print("frozen, geometric off", r);
  EXPECT_NEAR(r.pressure / p, 1.0, 2e-3);
  EXPECT_LT(r.unbalanced_force_ratio, 1e-4);
  EXPECT_GT(r.n_rattlers, 0u);  // measured 8 of 300
  // Isostatic counting: contacts >= translations of the kept particles (less the pinned one) + 1.
  const long excess = static_cast<long>(r.n_active_contacts) - static_cast<long>(r.n_unknowns);
  std::printf("  contacts %zu, unknowns %zu: %ld in excess, z = %.3f\n", r.n_active_contacts, r.n_unknowns, excess,
              2.0 * r.n_active_contacts / (r.n_particles - r.n_rattlers));
  EXPECT_GE(excess, 1);
  EXPECT_LE(excess, static_cast<long>(0.03 * r.n_active_contacts));  // measured 5 of 878
  // What the solver guarantees here: CHOLMOD factorised K (positive definite), a condition
  // estimate, the untethered system solved to round-off, no floppy mode.
  EXPECT_EQ(r.solver.backend, "cholmod");
  EXPECT_FALSE(r.solver.failed);
  EXPECT_TRUE(std::isfinite(r.solver.rcond));
  EXPECT_GT(r.solver.rcond, 1e-13);  // measured 4.9e-3 (rattlers out; K's scale is uniform without rotations)
  EXPECT_FALSE(r.singular);
  EXPECT_TRUE(r.floppy_modes.empty());
  EXPECT_LT(r.residual, 1e-10);  // measured 9e-15
  expect_coherent_diagnostics(r);
  // A finite and positive semi-definite, with the zero modes counting demands: relaxing a
  // strain costs no energy when the contact elongations it imposes are those of some particle
  // motion, and with e excess contacts the elongation space leaves room for >= 6 - e such strains.
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig(stiff::to_mandel(r.A));
  const Eigen::VectorXd lam = eig.eigenvalues();  // ascending
  int zero = 0;
  for (int k = 0; k < 6; ++k) zero += std::abs(lam[k]) < 1e-10 * lam[5];
  std::printf("  Mandel eigenvalues of A (Pa):");
  for (int k = 0; k < 6; ++k) std::printf(" %.3e", lam[k]);
  std::printf("; %d zero (>= 6 - excess = %ld)\n", zero, 6 - excess);
  EXPECT_GT(lam[0], -1e-10 * lam[5]);
  EXPECT_GE(zero, std::max(0L, 6 - excess));
  for (int k = zero; k < 6; ++k) EXPECT_GT(lam[k], 1e-6 * lam[5]);  // the others plainly positive
  const double B = stiff::bulk_modulus(r.A), G = stiff::shear_modulus(r.A);
  const double BV = stiff::bulk_modulus(r.A_affine), GV = stiff::shear_modulus(r.A_affine);
  std::printf("  B / B_Reuss - 1 = %.2e, G/B = %.3e (affine %.3f)\n", B / r.bulk_reuss - 1, G / B, GV / BV);
  EXPECT_LE(r.bulk_reuss, B);
  EXPECT_LE(B, BV);
  EXPECT_LT(B / r.bulk_reuss - 1, 3e-2);  // measured 6.7e-3
  EXPECT_LT(G / B, 3e-2);                 // measured 1.0e-2 (affine 0.60)
  EXPECT_GT(GV / BV, 0.3);

  // Prestress terms on: still symmetric (no tangential forces), and they matter here: G is of
  // the order of p, and they give the zero modes a stiffness of the order of p.
  const auto g = solve(net, true, stiff::Backend::automatic);
  print("frozen, geometric on", g);
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig_on(0.5 * (stiff::to_mandel(g.A) + stiff::to_mandel(g.A).transpose()));
  std::printf("  with prestress terms, Mandel eigenvalues (Pa):");
  for (int k = 0; k < 6; ++k) std::printf(" %.3e", eig_on.eigenvalues()[k]);
  std::printf("\n");
  if (zero > 0) EXPECT_GT(std::abs(eig_on.eigenvalues()[0]), 1e-3 * p);
  EXPECT_EQ(g.solver.backend, "cholmod");
  EXPECT_LT(g.residual, 1e-10);
  expect_coherent_diagnostics(g);
  const double G_on = stiff::shear_modulus(g.A);
  std::printf("  G with prestress terms / without = %.3f, G/p = %.0f\n", G_on / G, G_on / p);
  EXPECT_GT(G_on, 0.0);
  EXPECT_GT(std::abs(G_on / G - 1), 0.05);  // measured 0.24
}

// ---------------------------------------------------------------------------------------------
// Contacts exactly at the Coulomb limit: 500 spheres jammed frictionless at 976 kPa, mu = 0.4,
// 300 steps of axial compression at a constant strain rate (lateral stresses held),
// then the scene's relax stage back to the isotropic state: many contacts end on the cap.

// 500 spheres compressed frictionless to 976 kPa, sheared axially at mu = 0.4 for 300 steps,
// then relaxed back to the isotropic pressure (the scene's relax stage): contacts that slid are
// left exactly on the cap. `seed` is the scene's.
dem::Engine relaxed_after_shear(double mu, int seed) {
  const std::string full = scene_text(500, reference_pressure, mu, 1e-2, 1e-4, seed);
  const std::string head = full.substr(0, full.find("[[stage]]\nkind = \"relax\""));
  dem::Engine e = stiff_test::run_scene_text(head);  // generate + frictionless compress
  e.set_friction(mu);
  e.initialise_forces();
  dem::ServoTargets axial;
  axial.stress_controlled = {true, true, false};
  axial.stress = dem::Vec3::Constant(-reference_pressure);
  axial.strain_rate = dem::Vec3(0, 0, -1000.0);  // 1/s: inertial number ~1e-2, ~1 % axial strain in all
  for (int k = 0; k < 300; ++k) e.step(axial);
  {
    const auto loaded = stiff::network_from_state(e.state(), e.law());
    std::size_t n = 0;
    for (auto f : loaded.sliding) n += f;
    std::printf("  after 300 axial steps: sigma_33 / sigma_11 = %.2f, %zu of %zu contacts sliding\n",
                loaded.stress()(2, 2) / loaded.stress()(0, 0), n, loaded.n_contacts());
  }
  // The scene's relax stage (servo back to the isotropic pressure, mu = 0.4, ufr 1e-4).
  const dem::Scene scene = dem::parse_scene(full, "x.toml");
  e.mutable_state().stage_index = 2;
  e.mutable_state().stage_step = 0;
  if (!dem::run_scene(scene, e, {})) throw std::runtime_error("relaxed_after_shear: the relax stage did not finish");
  return e;
}

TEST(LibdemPackings, ContactsAtTheCoulombLimit) {
  const double mu = 0.4;
  // The first packing (scene seeds 11, 12, ...) whose frictional network, without the prestress
  // terms, has no floppy modes beyond the local spins, frozen, with the contacts at the cap kept
  // sliding and with the consistent active set, and whose active-set iteration settles in every
  // column. Seeds 11 and 12 of this kernel have a few collective floppy modes (CHOLMOD: not
  // positive definite; the solve then says A is not determined, as HardCases tests), and the
  // iteration can end on a set with floppy modes or cycle (it says so: converged false, a
  // warning). Which packing is which changes with the last bits of the force routine's
  // arithmetic; what is asserted below is what must hold once the iteration has settled.
  std::optional<dem::Engine> chosen;
  for (int seed = 11; seed < 27 && !chosen; ++seed) {
    dem::Engine candidate = relaxed_after_shear(mu, seed);
    const stiff::ContactNetwork n = stiff::network_from_state(candidate.state(), candidate.law());
    const auto f = solve(n, false, stiff::Backend::automatic);
    const auto sl = solve(n, false, stiff::Backend::automatic, stiff::ContactMode::sliding, false);
    bool well_posed = f.solver.backend == "cholmod" && f.residual < 1e-10 && sl.residual < 1e-10;
    double consistent_residual = 0;
    int settled = 0;
    if (well_posed)
      for (bool geometric : {false, true}) {
        const auto c = solve(n, geometric, stiff::Backend::automatic, stiff::ContactMode::sliding, true);
        for (const auto& cc : c.consistency) settled += cc.converged;
        if (!geometric) consistent_residual = c.residual;
      }
    std::printf("  seed %d: geometric off, frozen: %s, residual %.1e; sliding: residual %.1e; consistent: residual "
                "%.1e, %d of 12 columns settled\n",
                seed, f.solver.backend.c_str(), f.residual, sl.residual, consistent_residual, settled);
    well_posed = well_posed && consistent_residual < 1e-10 && settled == 12;
    if (well_posed) chosen = std::move(candidate);
  }
  ASSERT_TRUE(chosen.has_value());
  dem::Engine& e = *chosen;
  const dem::State& state = e.state();
  const stiff::ContactNetwork net = stiff::network_from_state(state, e.law());

  // The flagged contacts sit exactly on the cap; the candidates are those of them kept in the
  // solve (not on rattlers).
  const stiff::RattlerRemoval rattlers = stiff::remove_rattlers(net);
  std::size_t n_cap = 0, n_flagged = 0;
  double worst_cap = 0;
  for (std::size_t c = 0; c < net.n_contacts(); ++c) {
    if (!net.sliding[c]) continue;
    ++n_flagged;
    n_cap += rattlers.active_contact[c];
    worst_cap = std::max(worst_cap, std::abs(net.tangential_force[c].norm() / (mu * net.normal_force[c]) - 1));
  }
  {
    int near[3] = {0, 0, 0};  // active contacts not flagged, within 1e-3, 1e-5, 1e-7 of the cap
    for (std::size_t c = 0; c < net.n_contacts(); ++c) {
      if (net.sliding[c] || !rattlers.active_contact[c]) continue;
      const double margin = 1 - net.tangential_force[c].norm() / (mu * net.normal_force[c]);
      for (int b = 0; b < 3; ++b) near[b] += margin < std::pow(10.0, -3 - 2 * b);
    }
    std::printf("  below the cap, not flagged: %d within 1e-3, %d within 1e-5, %d within 1e-7\n", near[0], near[1], near[2]);
  }
  std::printf("  relaxed: %zu of %zu contacts at the cap (| |f_T| / mu f_N - 1 | <= %.1e), %zu of them kept\n", n_flagged,
              net.n_contacts(), worst_cap, n_cap);
  ASSERT_GT(n_cap, net.n_contacts() / 20);  // measured 23 % (with 100/s or 500 steps, 0 to 25 %: when the
                                           // relax stage stops decides it)
  EXPECT_LT(worst_cap, 1e-12);

  // Frozen, prestress off: symmetric.
  const auto frozen = solve(net, false, stiff::Backend::automatic);
  print("frozen, geometric off", frozen);
  EXPECT_EQ(frozen.solver.backend, "cholmod");
  EXPECT_LT(frozen.unbalanced_force_ratio, 1e-4);
  EXPECT_LT(stiff::major_symmetry_defect(frozen.A), 1e-10);
  EXPECT_LT(frozen.residual, 1e-10);
  expect_coherent_diagnostics(frozen);

  // Sliding in loading, no iteration: every candidate is assumed sliding, and the report says
  // how many would stop.
  const auto plain = solve(net, false, stiff::Backend::automatic, stiff::ContactMode::sliding, false);
  print("sliding loading, geometric off", plain);
  EXPECT_EQ(plain.n_sliding, n_cap);
  int stops = 0;
  for (const auto& cc : plain.consistency) {
    EXPECT_EQ(cc.n_sliding_assumed, static_cast<int>(n_cap));
    EXPECT_EQ(cc.n_start_sliding, 0);  // nothing at the cap is assumed sticking
    EXPECT_EQ(cc.iterations, 1);
    stops += cc.n_stop_sliding;
  }
  EXPECT_GT(stops, 0);
  expect_coherent_diagnostics(plain);
  {
    // The floppy modes of this non-symmetric K: how many the projection of the load on their
    // right null vectors (the criterion before the tether force was used) would call excited.
    std::vector<stiff::ContactState> states(net.n_contacts(), stiff::ContactState::sticking);
    for (std::size_t c = 0; c < net.n_contacts(); ++c)
      if (net.sliding[c] && rattlers.active_contact[c]) states[c] = stiff::ContactState::sliding;
    stiff::AssemblyOptions ao;
    ao.geometric = false;
    ao.contact_state = states;
    ao.contact_active = rattlers.active_contact;
    const auto as = stiff::assemble(net, plain.dofs, ao);
    int right = 0, tether = 0;
    for (const auto& m : stiff::find_spin_modes(as.K, as.load, plain.dofs, 1e-4)) right += m.load_projection > 1e-9;
    for (const auto& m : plain.floppy_modes) tether += m.excited;
    std::printf("  %zu floppy modes; excited by the right-null-vector projection: %d, by the tether force: %d "
                "(residual %.1e)\n", plain.floppy_modes.size(), right, tether, plain.residual);
  }

  // --consistent: each column converges to an active set its own increment agrees with.
  const auto t0 = Clock::now();
  const auto r = solve(net, false, stiff::Backend::automatic, stiff::ContactMode::sliding, true);
  print("sliding loading --consistent, geometric off", r);
  std::printf("  per column (11 22 33 23 13 12): sliding / solves:");
  for (const auto& cc : r.consistency) std::printf(" %d/%d", cc.n_sliding_assumed, cc.iterations);
  std::printf("; %.1f s\n", since(t0));
  EXPECT_EQ(r.solver.backend, "mumps");
  EXPECT_TRUE(r.defined);
  EXPECT_LT(r.residual, 1e-10);
  expect_coherent_diagnostics(r);
  for (int m = 0; m < 6; ++m) {
    const auto& cc = r.consistency[m];
    EXPECT_TRUE(cc.converged) << m;
    EXPECT_EQ(cc.n_stop_sliding, 0) << m;
    EXPECT_EQ(cc.n_start_sliding, 0) << m;
    EXPECT_LE(cc.n_sliding_assumed, static_cast<int>(n_cap)) << m;
    EXPECT_GE(cc.iterations, 1);
    // Recount from the returned increment: the contacts still sliding are the ones whose
    // plastic multiplier rate is positive (up to ties at round-off).
    const Eigen::VectorXd q = r.fluctuations.col(m);
    const stiff::Mat3 E = stiff::unit_strain(m);
    int positive = 0, tied = 0;
    auto u = [&](std::int32_t p) { return r.dofs.translation[p] >= 0 ? stiff::Vec3(q.segment<3>(r.dofs.translation[p])) : stiff::Vec3::Zero(); };
    auto th = [&](std::int32_t p) { return r.dofs.rotation[p] >= 0 ? stiff::Vec3(q.segment<3>(r.dofs.rotation[p])) : stiff::Vec3::Zero(); };
    for (std::size_t c = 0; c < net.n_contacts(); ++c) {
      if (!net.sliding[c] || r.dofs.rotation[net.first[c]] < 0 || r.dofs.rotation[net.second[c]] < 0) continue;
      const stiff::Vec3 dl = E * net.branch[c] + u(net.second[c]) - u(net.first[c]);
      const double lambda = stiff::plastic_multiplier_rate(net, c, dl, th(net.first[c]), th(net.second[c]));
      const double scale = net.tangential_stiffness[c] * dl.norm();
      if (lambda > 1e-6 * scale) ++positive;  // libstiff's tie tolerance (active_set.cpp)
      else if (lambda >= -1e-6 * scale) ++tied;
    }
    EXPECT_LE(positive, cc.n_sliding_assumed) << m;
    EXPECT_LE(cc.n_sliding_assumed, positive + tied) << m;
  }
  // Sliding changes the tensor and breaks major symmetry; frozen keeps it.
  std::printf("  |A_sliding - A_frozen| / |A_frozen| = %.3f; major-symmetry defect sliding %.3f, frozen %.1e\n",
              rel(r.A, frozen.A), stiff::major_symmetry_defect(r.A), stiff::major_symmetry_defect(frozen.A));
  EXPECT_GT(rel(r.A, frozen.A), 1e-2);
  EXPECT_GT(stiff::major_symmetry_defect(r.A), 1e-3);
  EXPECT_LT(stiff::shear_modulus(r.A), stiff::shear_modulus(frozen.A));  // sliding softens

  // With the prestress terms (the default) the consistent tangent is libdem's own one-sided
  // response: compare each column with a one-sided difference of apply_increment along it.
  const auto rg = solve(net, true, stiff::Backend::automatic, stiff::ContactMode::sliding, true);
  double worst = 0;
  for (int m = 0; m < 6; ++m) {
    EXPECT_TRUE(rg.consistency[m].converged);
    // The best of three steps: a step too large lets a contact just below the cap (not flagged,
    // |f_T| / mu f_N - 1 down to -1e-7 here, printed above) reach it within the step, so the
    // difference mixes two regimes (seen: 1e-4 at 1e-9 and 1e-10, 2e-6 at 1e-11, in two columns);
    // too small, round-off grows (1e-5 at 1e-11 in another). A wrong tangent fails at every step.
    double best = 1.0;
    for (double h : {1e-9, 1e-10, 1e-11})
      best = std::min(best, (stress_rate(state, e.law(), rg, net, m, h, true, mu) - rg.A.col(m)).norm() / rg.A.norm());
    worst = std::max(worst, best);
  }
  std::printf("  geometric on, consistent: max_m |A e_m - one-sided FD of apply_increment| / |A| = %.2e (best of 3 steps)\n", worst);
  EXPECT_LT(worst, 1e-5);

  // The re-solves on the previous factors (GMRES) reach what a factorisation per re-solve gives,
  // with fewer factorisations.
  stiff::SolveOptions ref_options = rg.options;
  ref_options.resolve_on_factors = false;
  const auto ref = stiff::static_solve(net, ref_options);
  int resolves = 0, factorisations = 0, gmres = 0;
  for (int m = 0; m < 6; ++m) {
    EXPECT_EQ(rg.consistency[m].n_sliding_assumed, ref.consistency[m].n_sliding_assumed) << m;
    EXPECT_EQ(rg.consistency[m].iterations, ref.consistency[m].iterations) << m;
    EXPECT_EQ(ref.consistency[m].gmres_iterations, 0) << m;
    resolves += rg.consistency[m].iterations - 1;
    factorisations += rg.consistency[m].factorisations;
    gmres += rg.consistency[m].gmres_iterations;
  }
  std::printf("  re-solves %d: %d factorisations and %d GMRES iterations; |A - A_refactorised| / |A| = %.1e; "
              "%.2f s against %.2f s\n", resolves, factorisations, gmres, rel(rg.A, ref.A), rg.timings.total,
              ref.timings.total);
  ASSERT_GT(resolves, 0);
  EXPECT_LT(factorisations, resolves);
  EXPECT_GT(gmres, 0);
  // Measured 5e-10 to 1.04e-9 (when the break-even counts were timed, the GMRES path varied with
  // the load), and the same with a 1e-13 GMRES tolerance: the conditioning of this K, not the
  // tolerance; 2.8e-8 on another packing. A wrong active set or re-solve would be off by > 1e-3.
  EXPECT_LT(rel(rg.A, ref.A), 1e-6);
  // The break-even counts come from the factorisations' work counts, so a second solve takes the
  // same path: the same factorisations and GMRES iterations in every column, and the same A.
  const auto again = solve(net, true, stiff::Backend::automatic, stiff::ContactMode::sliding, true);
  for (int m = 0; m < 6; ++m) {
    EXPECT_EQ(again.consistency[m].factorisations, rg.consistency[m].factorisations) << m;
    EXPECT_EQ(again.consistency[m].gmres_iterations, rg.consistency[m].gmres_iterations) << m;
    EXPECT_EQ(again.consistency[m].iterations, rg.consistency[m].iterations) << m;
  }
  EXPECT_LT(rel(again.A, rg.A), 1e-13);

  // Unloading sticks every contact: derived from the frozen solve, it equals its own solve.
  stiff::SolveOptions unload = rg.options;
  unload.direction = stiff::Direction::unloading;
  unload.consistent = false;
  unload.column_sign = {-1, -1, 1, -1, -1, -1};
  const auto direct = stiff::static_solve(net, unload);
  const auto derived = stiff::unloading_from_sticking(solve(net, true, stiff::Backend::automatic), net, unload);
  EXPECT_LT(rel(derived.A, direct.A), 1e-12);
  EXPECT_EQ(derived.n_sliding, 0u);
  int would_slide = 0;
  for (int m = 0; m < 6; ++m) {
    EXPECT_EQ(derived.consistency[m].n_start_sliding, direct.consistency[m].n_start_sliding) << m;
    EXPECT_EQ(derived.consistency[m].n_opening, direct.consistency[m].n_opening) << m;
    would_slide += derived.consistency[m].n_start_sliding;
  }
  std::printf("  unloading: %d contacts at the cap would slide (sum over columns)\n", would_slide);
  EXPECT_THROW(stiff::unloading_from_sticking(rg, net, unload), std::invalid_argument);  // rg slides
}

}  // namespace
