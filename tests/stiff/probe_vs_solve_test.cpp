// DEM probes (libdem/protocol/probe.hpp) against the static solve (libstiff) and closed forms: the two
// methods answer the same question (docs/design.md "One contact law, two uses"), so on the same state
// they must agree to the probes' nonlinearity and relaxation error. Measured values are printed;
// the tolerances are a few times them.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>

#include "libdem/protocol/probe.hpp"
#include "libdem/protocol/stages.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/probe_sets.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "libstiff/tensor/voigt.hpp"
#include "tests/dem/small_scene.hpp"
#include "tests/dem/small_states.hpp"
#include "tests/stiff/packings.hpp"

namespace {

using stiff_test::scene_text;

using stiff::Matrix6;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr double reference_pressure = 976e3;

double rel(const Matrix6& a, const Matrix6& b) { return stiff::frobenius_norm(a - b) / stiff::frobenius_norm(b); }

// Worst relative difference over the components of `ref` larger than 5% of its largest, and the
// worst difference over all components relative to that largest.
struct Difference {
  double significant = 0, overall = 0;
};
Difference difference(const Matrix6& a, const Matrix6& ref) {
  Difference d;
  const double scale = ref.cwiseAbs().maxCoeff();
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 6; ++k) {
      const double e = std::abs(a(i, k) - ref(i, k));
      d.overall = std::max(d.overall, e / scale);
      if (std::abs(ref(i, k)) > 0.05 * scale) d.significant = std::max(d.significant, e / std::abs(ref(i, k)));
    }
  return d;
}

// The static solve (prestress terms on) of `state`: the state a probe started from (after its
// pre-relaxation), with the engine's law.
stiff::StaticSolveResult solve(const dem::State& state, const dem::Engine& e,
                               stiff::ContactMode mode = stiff::ContactMode::frozen,
                               stiff::Direction direction = stiff::Direction::loading) {
  stiff::SolveOptions o;
  o.contacts = mode;
  o.direction = direction;
  o.consistent = mode == stiff::ContactMode::sliding;
  return stiff::static_solve(stiff::network_from_state(state, e.law()), o);
}

dem::ProbeResult probe(const dem::Engine& e, double strain, double tolerance,
                       dem::ProbeDirection direction = dem::ProbeDirection::loading, bool subtract = true) {
  dem::ProbeSettings s;
  s.strain = strain;
  s.tolerance = tolerance;
  s.direction = direction;
  s.subtract_drift = subtract;
  s.max_steps = 50000;
  return dem::run_probes(e, s);
}

void print_runs(const dem::ProbeResult& r) {
  std::printf("    steps / final ufr / s per column:");
  for (const auto& c : r.columns)
    std::printf(" %s %lld/%.1e/%.2f", dem::probe_column_names[c.column], static_cast<long long>(c.run.steps),
                c.run.unbalanced_force_ratio, c.run.seconds);
  std::printf("; zero probe %lld steps %.2f s (%lld contacts slid); total %.2f s\n", static_cast<long long>(r.zero.steps), r.zero.seconds, static_cast<long long>(r.zero.changes.slid),
              r.seconds);
}

// 1,000 spheres at 976 kPa relaxed at mu = 0.4, then mu raised to 1 (every contact sticks).
dem::Engine isotropic_packing_mu1() {
  dem::Engine e = stiff_test::run_scene_text(scene_text(1000, reference_pressure, 0.4, 1e-2, 1e-4));
  e.set_friction(1.0);
  e.initialise_forces();
  return e;
}

// ---------------------------------------------------------------------------------------------

TEST(ProbeConventions, OneVoigtConvention) {
  // Order 11, 22, 33, 23, 13, 12; shear columns carry 1/2 on both entries (engineering shear).
  const int pairs[6][2] = {{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}};
  for (int m = 0; m < 6; ++m) {
    const int i = pairs[m][0], j = pairs[m][1];
    EXPECT_EQ(stiff::voigt_pairs[m][0], i) << m;
    EXPECT_EQ(stiff::voigt_pairs[m][1], j) << m;
    EXPECT_EQ(stiff::voigt_index(i, j), m) << m;
    EXPECT_EQ(stiff::voigt_index(j, i), m) << m;
    dem::Mat3 E = dem::Mat3::Zero();
    E(i, j) = E(j, i) = i == j ? 1.0 : 0.5;
    EXPECT_EQ(dem::unit_strain(m), E) << m;
  }
  dem::Mat3 t;
  t << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  dem::Vector6 sym;
  sym << 1, 5, 9, 7, 5, 3;
  EXPECT_EQ(dem::voigt_of(t), sym);
  EXPECT_EQ(stiff::voigt_of_symmetric_part(t), sym);
  // Loading continues the triaxial path (axis 3 compressed); unloading reverses every column.
  const double loading[6] = {1, 1, -1, 1, 1, 1};
  for (int m = 0; m < 6; ++m) {
    EXPECT_EQ(dem::probe_sign(dem::ProbeDirection::loading, m), loading[m]);
    EXPECT_EQ(dem::probe_sign(dem::ProbeDirection::unloading, m), -loading[m]);
  }
}

TEST(ProbeConventions, RejectsBadSettings) {
  const dem::Material glass;
  dem::Engine e(dem::EngineSettings{}, dem::two_spheres(glass, 0.4, 1e-4, 1e-7));
  dem::ProbeSettings s;
  s.strain = 0;
  EXPECT_THROW(dem::run_probes(e, s), std::invalid_argument);
  s = {};
  s.max_steps = 10;
  EXPECT_THROW(dem::run_probes(e, s), std::invalid_argument);
  s = {};
  s.unload_first = 3e-5;  // loading probes: unload-first does not apply
  EXPECT_THROW(dem::run_probes(e, s), std::invalid_argument);
  s.direction = dem::ProbeDirection::unloading;
  s.unload_first = -1;
  EXPECT_THROW(dem::run_probes(e, s), std::invalid_argument);
  EXPECT_THROW(dem::parse_probe_direction("sideways"), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// FCC lattice under isotropic compression (overlap 2e-3 R): every site is a centre of symmetry,
// so the response is affine and the static solve's A (prestress terms on) equals the affine one
// and, without those terms, the closed form. The probes must give it to their nonlinearity
// (relative overlap change per strain ~ 1/1e-3), with no relaxation at all.

TEST(ProbeLattice, FccProbeIsTheAffineTensor) {
  const double R = 1e-4, d = 2 * R * (1 - 1e-3);
  const auto law = stiff_test::glass(1.0);
  dem::State s = stiff_test::fcc_lattice(3, d, R, law);
  const dem::Material glass;
  for (std::size_t a = 0; a < s.particles.size(); ++a) {
    s.particles.mass[a] = glass.density * 4.0 / 3.0 * M_PI * R * R * R;
    s.particles.inertia[a] = 0.4 * s.particles.mass[a] * R * R;
  }
  dem::EngineSettings settings;
  settings.skin = 0.1 * 2 * R;
  dem::Engine e(settings, s);
  e.initialise_forces();

  const auto net = stiff::network_from_state(e.state(), e.law());
  stiff::SolveOptions o;
  const auto with = stiff::static_solve(net, o);
  o.geometric = false;
  const auto without = stiff::static_solve(net, o);
  const double K_N = net.normal_stiffness[0], K_T = net.tangential_stiffness[0];
  Matrix6 closed = Matrix6::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) closed(i, j) = i == j ? std::sqrt(2.0) * (K_N + K_T) / d : (K_N - K_T) / (std::sqrt(2.0) * d);
    closed(i + 3, i + 3) = (K_N + K_T) / (std::sqrt(2.0) * d);
  }
  ASSERT_LT(rel(without.A, closed), 1e-8);
  ASSERT_LT(rel(with.A, with.A_affine), 1e-8);

  double previous = 0;
  for (double h : {1e-5, 1e-6, 1e-7}) {
    const auto r = probe(e, h, 1e-9);
    const double err = rel(r.A, with.A), err_closed = rel(r.A, closed);
    std::printf("  FCC h = %.0e: |A_probe - A_solve| / |A_solve| = %.2e (vs closed form without prestress %.2e), "
                "major-symmetry defect %.1e, drift %.1e\n",
                h, err, err_closed, stiff::major_symmetry_defect(r.A), rel(r.A_raw, r.A));
    print_runs(r);
    EXPECT_TRUE(r.converged);
    for (const auto& c : r.columns) {
      EXPECT_EQ(c.run.steps, c.run.strain_steps) << "an affine response needs no relaxation";
      EXPECT_EQ(c.run.changes.opened + c.run.changes.closed + c.run.changes.started_sliding, 0);
    }
    EXPECT_LT(err, 3e-4 * h / 1e-6 + 1e-6);  // measured 1.0e-3, 1.0e-4, 1.0e-5: linear in h
    EXPECT_LT(err_closed, 5e-3);              // the prestress terms, ~ p / K ~ 1e-3
    if (previous > 0) EXPECT_LT(err, 0.3 * previous);
    previous = err;
  }
}

// ---------------------------------------------------------------------------------------------
// A random packing made here: mu = 1 probes (every contact sticks) against the frozen static
// solve of the same state (prestress terms on: the probes measure the Cauchy stress change of a
// deforming cell, which is what those terms are). Convergence with the probe size.

TEST(ProbeVsSolve, MuOneProbesMatchTheFrozenSolve) {
  const dem::Engine e = isotropic_packing_mu1();
  stiff::StaticSolveResult s;
  std::int64_t prerelaxation_steps = -1;
  for (double h : {1e-5, 1e-6, 1e-7}) {
    const auto r = probe(e, h, 1e-7);
    if (prerelaxation_steps < 0) {  // every probe starts from the same pre-relaxed state
      prerelaxation_steps = r.prerelaxation.steps;
      const auto t0 = Clock::now();
      s = solve(r.start, e);
      std::printf("  pre-relaxation: %lld steps to ufr %.1e (from %.1e), |d sigma| %.3g Pa\n",
                  static_cast<long long>(r.prerelaxation.steps), r.prerelaxation.unbalanced_force_ratio,
                  dem::unbalanced_force_ratio(e.state()), r.prerelaxation.stress_change.norm());
      std::printf("  static solve (frozen, geometric on): %.2f s, B %.4e Pa, G %.4e Pa, ufr %.1e\n", since(t0),
                  stiff::bulk_modulus(s.A), stiff::shear_modulus(s.A), s.unbalanced_force_ratio);
      std::printf("  probe size | |A_p - A_s|/|A_s| | worst significant component | worst / max|A| | defect | drift\n");
    }
    EXPECT_EQ(r.prerelaxation.steps, prerelaxation_steps);
    const Difference d = difference(r.A, s.A);
    std::printf("  %.0e | %.2e | %.2e | %.2e | %.1e | %.1e\n", h, rel(r.A, s.A), d.significant, d.overall,
                stiff::major_symmetry_defect(r.A), rel(r.A_raw, r.A));
    print_runs(r);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(d.significant, 1e-2) << h;
    EXPECT_LT(d.overall, 1e-2) << h;
  }
}

// The zero-increment probe matters: from a state that is not in equilibrium (every particle
// moved by a random 1/100 of the mean overlap), the stress drifts while the packing relaxes by
// as much as the probe's own increment. Subtracted, the probes still give the solve's A; not
// subtracted, they are far off.

TEST(ProbeVsSolve, ZeroIncrementProbeRemovesTheDrift) {
  dem::Engine e = isotropic_packing_mu1();
  const auto s = solve(e.state(), e);
  double mean_overlap = 0;
  int n = 0;
  for (double ov : e.state().pair_forces.overlap)
    if (ov > 0) mean_overlap += ov, ++n;
  mean_overlap /= n;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  dem::State& st = e.mutable_state();
  const dem::Mat3 H_inv = st.cell.H.inverse();
  for (auto& x : st.particles.position) x += H_inv * (1e-2 * mean_overlap * dem::Vec3(u(rng), u(rng), u(rng)));
  e.initialise_forces();
  const double ufr0 = dem::unbalanced_force_ratio(e.state());

  // Probed as given (no pre-relaxation), so that the whole relaxation is drift.
  dem::ProbeSettings ps;
  ps.strain = 1e-6;
  ps.tolerance = 1e-7;
  ps.prerelax_factor = 0;
  const auto r = dem::run_probes(e, ps);
  print_runs(r);
  const Difference with = difference(r.A, s.A), without = difference(r.A_raw, s.A);
  double drift = 0;
  for (const auto& c : r.columns) drift = std::max(drift, c.drift.norm() / (c.stress_change - c.drift).norm());
  std::printf("  perturbed state: ufr %.1e; max |drift| / |probe increment| %.2f; worst component vs solve: "
              "subtracted %.2e, not subtracted %.2e (%.2e over max|A|)\n",
              ufr0, drift, with.significant, without.significant, without.overall);
  EXPECT_GT(drift, 0.1);
  EXPECT_LT(with.significant, 2e-2);
  EXPECT_GT(without.overall, 5 * with.overall);
  EXPECT_GT(without.overall, 5e-2);
}

// ---------------------------------------------------------------------------------------------
// A star point on a triaxial path: 500 spheres jammed at 976 kPa, mu = 0.4, axis 3 compressed at
// a constant rate with the lateral stresses held, then relaxed at fixed cell (the probes'
// pre-relaxation). The contacts that slid along the path are at the cap. Unloading probes
// (mu = 0.4) reverse the path, those contacts stick, and A is nearly major-symmetric, close to
// the frozen solve; loading probes keep many of them sliding and major symmetry is lost.

// Contacts within 1e-6 of the cap after the probes' pre-relaxation (run_probes with no column).
std::int64_t at_cap_after_prerelaxation(const dem::Engine& e, double tolerance) {
  dem::ProbeSettings s;
  s.tolerance = tolerance;
  s.max_steps = 50000;
  s.columns = {false, false, false, false, false, false};
  return dem::run_probes(e, s).n_sliding;
}

// 500 spheres compressed frictionless to 976 kPa, then at mu = 0.4 compressed axially for 1000
// steps at a constant rate with the lateral stresses held: contacts that slid are on the cap. The
// first packing (scene seeds 11, 12, ...) whose probes' pre-relaxation, to 1e-7 and to 1e-8,
// leaves more than 2 % of the contacts there: how many stay depends on where the relaxation
// happens to stop (0 to 7 % at one packing over 250-step longer paths, with the old kernel and
// the new alike), not on the path.
dem::Engine sheared_packing(double mu, int count = 500) {
  for (int seed = 11; seed < 27; ++seed) {
    const std::string full = scene_text(count, reference_pressure, mu, 1e-2, 1e-4, seed);
    dem::Engine e = stiff_test::run_scene_text(full.substr(0, full.find("[[stage]]\nkind = \"relax\"")));  // generate + compress
    e.set_friction(mu);
    e.initialise_forces();
    dem::ServoTargets axial;
    axial.stress_controlled = {true, true, false};
    axial.stress = dem::Vec3::Constant(-reference_pressure);
    axial.strain_rate = dem::Vec3(0, 0, -200.0);
    for (int k = 0; k < 1000; ++k) e.step(axial);
    const auto contacts = static_cast<std::int64_t>(stiff::network_from_state(e.state(), e.law()).n_contacts());
    const std::int64_t at_cap7 = at_cap_after_prerelaxation(e, 1e-7), at_cap8 = at_cap_after_prerelaxation(e, 1e-8);
    std::printf("  seed %d: %lld and %lld of %lld contacts on the cap after pre-relaxation to 1e-7, 1e-8\n", seed,
                static_cast<long long>(at_cap7), static_cast<long long>(at_cap8), static_cast<long long>(contacts));
    if (at_cap7 > contacts / 50 && at_cap8 > contacts / 50) return e;
  }
  throw std::runtime_error("sheared_packing: no packing keeps contacts on the cap");
}

TEST(ProbeVsSolve, UnloadingProbesAreNearlyMajorSymmetric) {
  const double mu = 0.4;
  dem::Engine e = sheared_packing(mu);
  std::printf("  triaxial path: eps33 = %.2e, sigma33 / sigma11 = %.3f\n", e.state().strain(2, 2),
              e.stress()(2, 2) / e.stress()(0, 0));

  const auto un = probe(e, 1e-6, 1e-7, dem::ProbeDirection::unloading);
  const auto lo = probe(e, 1e-6, 1e-7, dem::ProbeDirection::loading);
  EXPECT_EQ(un.prerelaxation.steps, lo.prerelaxation.steps);
  std::printf("  pre-relaxation: %lld steps to ufr %.1e (from %.1e), %lld contacts slid in it\n",
              static_cast<long long>(un.prerelaxation.steps), un.prerelaxation.unbalanced_force_ratio,
              dem::unbalanced_force_ratio(e.state()), static_cast<long long>(un.prerelaxation.changes.slid));
  const auto frozen = solve(un.start, e);
  const auto sliding = solve(un.start, e, stiff::ContactMode::sliding, stiff::Direction::loading);
  std::printf("  %lld of %lld contacts sliding at the start\n", static_cast<long long>(un.n_sliding),
              static_cast<long long>(un.n_contacts));
  for (const auto* r : {&un, &lo}) {
    const bool unloading = r == &un;
    std::printf("  %s: major-symmetry defect %.2e; |A - A_frozen|/|A_frozen| %.2e, |A - A_sliding,consistent| %.2e\n",
                unloading ? "unloading" : "loading", stiff::major_symmetry_defect(r->A), rel(r->A, frozen.A),
                rel(r->A, sliding.A));
    print_runs(*r);
    std::printf("    slid / started / stopped / opened / closed per column:");
    for (const auto& c : r->columns)
      std::printf(" %lld/%lld/%lld/%lld/%lld", static_cast<long long>(c.run.changes.slid),
                  static_cast<long long>(c.run.changes.started_sliding), static_cast<long long>(c.run.changes.stopped_sliding),
                  static_cast<long long>(c.run.changes.opened), static_cast<long long>(c.run.changes.closed));
    std::printf("\n");
  }
  std::printf("  static solve major-symmetry defects: frozen %.2e, sliding consistent %.2e\n",
              stiff::major_symmetry_defect(frozen.A), stiff::major_symmetry_defect(sliding.A));
  ASSERT_GT(un.n_sliding, un.n_contacts / 50);  // measured 67 of 1291 within 1e-6 of the cap
  // Measured (h = 1e-6): defect unloading 6.1e-2, loading 1.45e-1; unloading 6.3e-2 from the frozen
  // solve. Not closer: contacts just inside the cone (within ~|d f_T| / |f_T| ~ 1e-3 of the cap)
  // reach it in either direction; the smaller probe below shows how this shrinks.
  EXPECT_LT(stiff::major_symmetry_defect(un.A), 0.1);
  EXPECT_LT(rel(un.A, frozen.A), 0.1);
  // Measured 2.4 times (and 1.95 times at another packing).
  EXPECT_GT(stiff::major_symmetry_defect(lo.A), 1.5 * stiff::major_symmetry_defect(un.A));
  const auto un7 = probe(e, 1e-7, 1e-8, dem::ProbeDirection::unloading);
  const auto lo7 = probe(e, 1e-7, 1e-8, dem::ProbeDirection::loading);
  std::printf("  h = 1e-7 (tolerance 1e-8): defect unloading %.2e, loading %.2e; unloading vs frozen %.2e\n",
              stiff::major_symmetry_defect(un7.A), stiff::major_symmetry_defect(lo7.A), rel(un7.A, frozen.A));
  std::printf("    slid per column, unloading / loading:");
  for (int m = 0; m < 6; ++m)
    std::printf(" %lld/%lld", static_cast<long long>(un7.columns[m].run.changes.slid),
                static_cast<long long>(lo7.columns[m].run.changes.slid));
  std::printf("\n");
}

// Unload first (ProbeSettings::unload_first): a star point of a triaxial test (1,000 spheres,
// 976 kPa, mu = 0.4, gamma / Phi0 = 0.2 to 0.5, as the quick scene's stars 3 to 5) probed unloading as stored
// and from the middle of a small unload-reload loop (back 20 probe strains, forward 10). As
// stored, contacts just inside the cone reach it under the probes and A is ~5% from major
// symmetry; from the loop almost nothing slides, A is the frozen static solve of that state
// and major-symmetric up to the prestress terms (the solve's own defect).
// The first star point of gamma / Phi0 = 0.2, 0.25, ... 0.5 whose pre-relaxed state has more than
// 10 contacts on the cap: how many stay there depends on where the relaxation happens to stop
// (0 to ~40 at one star point as the last bits of the trajectory change).
dem::Engine star_point_with_contacts_on_the_cap() {
  const std::string text = scene_text(1000, reference_pressure, 0.4, 1e-2, 1e-4) +
                           "[[stage]]\nkind = \"triaxial\"\nfriction = 0.4\nstrain_per_step = 1e-6\nphi0 = 3.81e-3\n"
                           "star_points = [0.2, 0.25, 0.3, 0.35, 0.4, 0.5]\n"
                           "star_unbalanced_force_ratio = 1e-5\nstar_stress_tolerance = 1e-3\n";
  const dem::Scene scene = dem::parse_scene(text, "x.toml");
  dem::Engine engine = dem::make_engine(scene, dem::generate_gas(scene));
  std::optional<dem::Engine> found;
  dem::RunHooks hooks;
  hooks.star_checkpoint = [&](const dem::State& s, const std::string& label, const dem::StarPoint&) {
    if (found) return;
    dem::Engine candidate = dem::make_engine(scene, s);
    const std::int64_t at_cap = at_cap_after_prerelaxation(candidate, 1e-8);
    std::printf("  %s: %lld contacts on the cap after pre-relaxation\n", label.c_str(), static_cast<long long>(at_cap));
    if (at_cap > 10) found = std::move(candidate);
  };
  hooks.stop = [&](const dem::State&) { return found.has_value(); };
  dem::run_scene(scene, engine, hooks);
  if (!found) throw std::runtime_error("no star point with more than 10 contacts on the cap");
  return std::move(*found);
}

TEST(ProbeVsSolve, UnloadFirstProbesMatchTheFrozenSolveAndAreMajorSymmetric) {
  const double h = 1e-7;
  const dem::Engine e = star_point_with_contacts_on_the_cap();
  dem::ProbeSettings s;
  s.strain = h;
  s.tolerance = 1e-8;
  s.direction = dem::ProbeDirection::unloading;
  s.max_steps = 50000;
  const auto as_stored = dem::run_probes(e, s);
  s.unload_first = dem::default_unload_factor * h;
  const auto t0 = Clock::now();
  const auto un = dem::run_probes(e, s);
  const double probe_seconds = since(t0);
  const auto t1 = Clock::now();
  const auto frozen = solve(un.start, e, stiff::ContactMode::frozen, stiff::Direction::unloading);
  const double solve_seconds = since(t1);
  const auto frozen_stored = solve(as_stored.start, e, stiff::ContactMode::frozen, stiff::Direction::unloading);

  const auto& u = un.unload.changes;
  const auto& b = un.reload.changes;
  std::printf("  star point: p %.4g kPa, sigma33/sigma11 %.3f; unload %.0e then reload %.0e: at the cap %lld -> %lld "
              "-> %lld of %lld contacts, %lld then %lld slid; p after %.4g kPa\n",
              -e.stress().trace() / 3e3, e.stress()(2, 2) / e.stress()(0, 0), s.unload_first,
              s.reload_fraction * s.unload_first, static_cast<long long>(u.at_cap_before),
              static_cast<long long>(u.at_cap_after), static_cast<long long>(b.at_cap_after),
              static_cast<long long>(b.contacts_after), static_cast<long long>(u.slid), static_cast<long long>(b.slid),
              un.pressure / 1e3);
  std::int64_t slid = 0, slid_stored = 0;
  std::printf("    slid per column, from the loop / as stored:");
  for (int m = 0; m < 6; ++m) {
    slid = std::max(slid, un.columns[m].run.changes.slid);
    slid_stored = std::max(slid_stored, as_stored.columns[m].run.changes.slid);
    std::printf(" %lld/%lld", static_cast<long long>(un.columns[m].run.changes.slid),
                static_cast<long long>(as_stored.columns[m].run.changes.slid));
  }
  std::printf("\n");
  print_runs(un);
  const Difference d = difference(un.A, frozen.A), d_stored = difference(as_stored.A, frozen_stored.A);
  const double defect = stiff::major_symmetry_defect(un.A), solve_defect = stiff::major_symmetry_defect(frozen.A);
  std::printf("  vs the frozen solve (geometric on): from the loop whole %.2e, worst significant component %.2e, "
              "worst / max|A| %.2e; as stored worst %.2e\n  major-symmetry defect: probes from the loop %.2e, as "
              "stored %.2e; solve %.2e; probes %.2f s, solve %.2f s\n",
              rel(un.A, frozen.A), d.significant, d.overall, d_stored.significant, defect,
              stiff::major_symmetry_defect(as_stored.A), solve_defect, probe_seconds, solve_seconds);
  EXPECT_TRUE(un.converged);
  ASSERT_GT(u.at_cap_before, 10);             // the path left contacts on the cap
  EXPECT_LE(b.at_cap_after, 2);               // the loop took them off it
  EXPECT_LE(slid, 12);                        // and the probes left them off (measured up to 7 of ~2,900
                                              // contacts; as stored, 68 to 303)
  EXPECT_GT(slid_stored, 10 * std::max<std::int64_t>(slid, 1));
  // Measured: worst significant component 5.8e-3 (as stored 6.4e-2), whole tensor 8.2e-4; defect 1.05e-3
  // against the solve's 6.3e-4 (as stored 4.9e-2).
  EXPECT_LT(d.significant, 1e-2);
  EXPECT_LT(d.overall, 2e-3);
  EXPECT_LT(defect, 3 * solve_defect);
  EXPECT_GT(stiff::major_symmetry_defect(as_stored.A), 10 * solve_defect);
}

// Loading at mu = 0.4 from a state with contacts on the cap: each probe column against the
// static solve (sliding, loading) that assumes exactly the contacts the probe column saw slide.
// With the same contact states the two methods must agree (the issue asks 5%); with the
// solve's own consistent active set they differ by the contacts just inside the cone that the
// finite probe pushes onto it, which the printout counts.
TEST(ProbeVsSolve, SlidingLoadingMatchesTheSolveOnTheProbesSlidingSet) {
  const double mu = 0.4;
  dem::Engine e = sheared_packing(mu);

  const auto lo = probe(e, 1e-7, 1e-8, dem::ProbeDirection::loading);
  const stiff::ContactNetwork base = stiff::network_from_state(lo.start, e.law());
  const auto consistent = solve(lo.start, e, stiff::ContactMode::sliding, stiff::Direction::loading);
  const stiff::ProbeSetSolve sets = stiff::solve_on_probe_sliding_sets(base, lo, {});
  const Matrix6& same_set = sets.A;
  double worst_column = 0;
  // The start state's contacts by particle pair (the probes' pair keys: lower index << 32 | higher).
  std::vector<std::uint64_t> start_keys;
  for (std::size_t c = 0; c < base.n_contacts(); ++c) {
    const auto i = static_cast<std::uint64_t>(std::min(base.first[c], base.second[c]));
    const auto j = static_cast<std::uint64_t>(std::max(base.first[c], base.second[c]));
    start_keys.push_back(i << 32 | j);
  }
  std::sort(start_keys.begin(), start_keys.end());
  for (int m = 0; m < 6; ++m) {
    EXPECT_TRUE(sets.defined[m]);
    // The solve's sliding set is exactly the pairs that slid and are contacts of the start state
    // (the others touched only during the probe: closed, and some opened again).
    std::size_t slid_start_contacts = 0;
    for (std::uint64_t key : lo.columns[m].run.slid_pairs)
      slid_start_contacts += std::binary_search(start_keys.begin(), start_keys.end(), key);
    EXPECT_EQ(sets.n_sliding[m], slid_start_contacts);
    const double d = (same_set.col(m) - lo.A.col(m)).norm() / lo.A.col(m).norm();
    worst_column = std::max(worst_column, d);
    std::printf("  column %s: probe slid %zu contacts (consistent solve: %d); |A e_m| differs by %.2e "
                "(consistent set: %.2e)\n",
                dem::probe_column_names[m], sets.n_sliding[m], consistent.consistency[m].n_sliding_assumed, d,
                (consistent.A.col(m) - lo.A.col(m)).norm() / lo.A.col(m).norm());
  }
  const Difference d = difference(lo.A, same_set);
  std::printf("  probe vs solve on the probe's sliding sets: whole %.2e, worst significant component %.2e; "
              "vs the consistent solve: whole %.2e\n",
              rel(lo.A, same_set), d.significant, rel(lo.A, consistent.A));
  EXPECT_GT(lo.n_sliding, lo.n_contacts / 50);
  EXPECT_LT(rel(lo.A, same_set), 0.05);
  EXPECT_LT(worst_column, 0.05);
}

}  // namespace
