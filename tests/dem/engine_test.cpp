// The engine: servo, determinism, restart, and paying only for the effects a scene calls for.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <random>

#include "libdem/engine/observables.hpp"
#include "libdem/parallel/reduce.hpp"
#include "libdem/protocol/stages.hpp"
#include "tests/dem/engine_helpers.hpp"

using namespace dem;


TEST(Engine, ServoReachesItsTargetInEquilibrium) {
  const Scene scene = small_scene(300, 1e5, 0.0);
  Engine engine = make_engine(scene, generate_gas(scene));
  run_scene(scene, engine, {});
  const Observables o = measure(engine.state());
  EXPECT_NEAR(o.pressure / 1e5, 1.0, 1e-3);
  EXPECT_LE(o.unbalanced_force_ratio, 1e-3);
  EXPECT_NEAR(o.stress(0, 0), o.stress(2, 2), 2e-3 * o.pressure);  // each axis servoed
  EXPECT_GT(o.solid_fraction, 0.6);
  EXPECT_LT(o.solid_fraction, 0.66);
  EXPECT_GT(o.coordination_no_rattlers, 5.9);
}

TEST(Engine, BitwiseIdenticalWithOneAndTwoThreads) {
  // Large enough that every loop runs in parallel (see parallel_threshold).
  const Scene scene = small_scene(3000, 1e6, 0.4);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  Engine one = make_engine(scene, generate_gas(scene));
  advance(one, scene, 1500);
  omp_set_num_threads(2);
  Engine two = make_engine(scene, generate_gas(scene));
  advance(two, scene, 1500);
  omp_set_num_threads(before);
  ASSERT_GT(static_cast<std::int64_t>(one.state().pairs.size()), 4 * parallel_threshold);
  ASSERT_GT(measure(one.state()).n_contacts, 1000);
  expect_bitwise_equal(one.state(), two.state());
}

TEST(Engine, EveryForceKernelGivesBitwiseTheSameRun) {
  // The scalar, AVX2 and AVX-512 pair sweeps (libdem/force/pair_sweep.hpp) on a compressing,
  // frictional packing with a moving cell; 401 spheres so that chunks end with a partial pack.
  const Scene scene = small_scene(401, 1e6, 0.4);
  const ForceKernel before = force_kernel();
  std::vector<State> runs;
  for (ForceKernel k : {ForceKernel::scalar, ForceKernel::avx2, ForceKernel::avx512}) {
    if (!force_kernel_supported(k)) continue;
    select_force_kernel(k);
    Engine e = make_engine(scene, generate_gas(scene));
    advance(e, scene, 1500);
    // Spin a few particles fast enough that most of their contacts twist beyond the series'
    // range (|twist| = dt |w . n| / 2 > 1e-3 per step): those lanes take the cos / sin fix-up.
    State& s = e.mutable_state();
    for (std::size_t a = 0; a < s.particles.size(); a += 7)
      s.particles.angular_velocity[a] = Vec3(0, 0, 2e-2 / s.time_step);
    advance(e, scene, 20);
    runs.push_back(e.state());
    std::printf("  %s: %zu pairs, %lld contacts\n", force_kernel_name(k), runs.back().pairs.size(),
                static_cast<long long>(measure(runs.back()).n_contacts));
  }
  select_force_kernel(before);
  ASSERT_GE(runs.size(), 1u);
  ASSERT_GT(measure(runs.front()).n_contacts, 100);
  for (std::size_t r = 1; r < runs.size(); ++r) expect_bitwise_equal(runs.front(), runs[r]);
}

// The SIMD pair kernels instantiate the law's templates (libdem/contact/) on their packs: after
// evaluate_forces every pair's force and tangential history must be what the law itself gives,
// computed here pair by pair from HertzMindlin and tangential_update, on a frictional packing with
// random velocities and spins and a moving cell, for every kernel this CPU has.
TEST(Engine, EveryPairForceIsTheContactLaws) {
  const Scene scene = small_scene(401, 1e6, 0.4);
  Engine e = make_engine(scene, generate_gas(scene));
  advance(e, scene, 1500);
  State start = e.state();
  const double dt = start.time_step;
  std::mt19937 rng(11);
  std::normal_distribution<double> z(0.0, 1.0);
  auto random = [&] { return Vec3(z(rng), z(rng), z(rng)); };
  // Slips of ~1e-3 of a mean overlap per step and twists up to the series' edge.
  const double R = start.particles.radius[0];
  for (std::size_t p = 0; p < start.particles.size(); ++p) {
    start.particles.velocity[p] = 1e-6 * R / dt * random();
    start.particles.angular_velocity[p] = 1e-6 / dt * random();
  }
  Mat3 dH;
  for (int a = 0; a < 9; ++a) dH(a / 3, a % 3) = 1e-8 * z(rng);
  dH = dH * start.cell.H;
  const HertzMindlin& law = e.law();
  const ForceKernel before = force_kernel();
  for (ForceKernel kernel : {ForceKernel::scalar, ForceKernel::avx2, ForceKernel::avx512}) {
    if (!force_kernel_supported(kernel)) continue;
    select_force_kernel(kernel);
    State s = start;
    evaluate_forces(law, dH, dt, s);
    const Particles& P = start.particles;
    const Mat3& H = start.cell.H;
    double worst = 0;
    int touching = 0, sliding = 0;
    for (std::size_t k = 0; k < start.pairs.size(); ++k) {
      const std::int32_t i = start.pairs.first[k], j = start.pairs.second[k];
      const Vec3 ds = P.position[j] + start.pairs.shift[k].cast<double>() - P.position[i];
      const double r = (H * ds).norm(), overlap = P.radius[i] + P.radius[j] - r;
      if (overlap <= 0) {
        EXPECT_EQ(s.pair_forces.force[k], Vec3::Zero()) << k;
        continue;
      }
      ++touching;
      const Vec3 n = H * ds / r;
      const double R_eff = HertzMindlin::effective_radius(P.radius[i], P.radius[j]);
      const double f_N = law.normal_force(overlap, R_eff), K_T = law.tangential_stiffness(overlap, R_eff);
      // The motion over the increment: the branch changes by dH ds_old + dt v_rel, ds_old = ds - dt H^-1 v_rel.
      const Vec3 v_rel = P.velocity[j] - P.velocity[i];
      const Vec3 dl = dH * (ds - dt * H.inverse() * v_rel) + dt * v_rel;
      const Vec3 spin = (P.radius[i] - overlap / 2) * P.angular_velocity[i] +
                        (P.radius[j] - overlap / 2) * P.angular_velocity[j];
      const Vec3 slip = dl - dt * spin.cross(n);
      const double twist = 0.5 * dt * (P.angular_velocity[i] + P.angular_velocity[j]).dot(n);
      const TangentialHistory old{start.history.tangential_force[k], start.history.normal[k],
                                  start.history.sliding[k] != 0};
      bool slides = false;
      const Vec3 ft = tangential_update(law, old, n, twist, f_N, K_T, slip, slides);
      const Vec3 F = f_N * n + ft;
      worst = std::max(worst, (s.pair_forces.force[k] - F).norm() / F.norm());
      worst = std::max(worst, (s.history.tangential_force[k] - ft).norm() / F.norm());
      EXPECT_EQ(s.history.sliding[k] != 0, slides) << k;
      sliding += slides;
    }
    std::printf("  %s: %d touching pairs (%d sliding), max relative difference from the law %.1e\n",
                force_kernel_name(kernel), touching, sliding, worst);
    EXPECT_GT(touching, 100);
    EXPECT_LT(worst, 1e-12);
  }
  select_force_kernel(before);
}

// A frictional packing with random velocities and spins, and pairs in the skin (idle packs of
// the pair sweep), for the gather tests below.
State moving_packing(const Scene& scene) {
  Engine e = make_engine(scene, generate_gas(scene));
  advance(e, scene, 1500);
  State s = e.state();
  std::mt19937 rng(5);
  std::normal_distribution<double> z(0.0, 1.0);
  const double R = s.particles.radius[0], dt = s.time_step;
  for (std::size_t p = 0; p < s.particles.size(); ++p) {
    s.particles.velocity[p] = 1e-6 * R / dt * Vec3(z(rng), z(rng), z(rng));
    s.particles.angular_velocity[p] = 1e-6 / dt * Vec3(z(rng), z(rng), z(rng));
  }
  return s;
}

// The gather (and the sweep's per-pair record it reads) against the sums written out here from
// the pair forces: each particle's force and torque, -(R - delta / 2) n x F per pair, summed over
// its pairs in adjacency order, bitwise, pairs out of contact included (with their own overlap,
// whatever the sweep stored for them), for every kernel.
TEST(Engine, GatherSumsEachParticlesPairsInAdjacencyOrder) {
  const Scene scene = small_scene(401, 1e6, 0.4);
  const State start = moving_packing(scene);
  const HertzMindlin law = HertzMindlin::of(scene.material, 0.4);
  const ForceKernel before = force_kernel();
  for (ForceKernel kernel : {ForceKernel::scalar, ForceKernel::avx2, ForceKernel::avx512}) {
    if (!force_kernel_supported(kernel)) continue;
    select_force_kernel(kernel);
    State s = start;
    evaluate_forces(law, Mat3::Zero(), s.time_step, s);
    const PairList& list = s.pairs;
    const PairForces& pf = s.pair_forces;
    int apart = 0, mismatched = 0;
    for (std::size_t k = 0; k < list.size(); ++k) apart += pf.overlap[k] <= 0;
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      Vec3 f = Vec3::Zero(), t = Vec3::Zero();
      for (std::int32_t e = list.adjacency_offset[i]; e < list.adjacency_offset[i + 1]; ++e) {
        const std::size_t k = static_cast<std::size_t>(list.adjacency[e] >> 1);
        f += ((list.adjacency[e] & 1) ? 1.0 : -1.0) * pf.force[k];
        t -= (s.particles.radius[i] - 0.5 * pf.overlap[k]) * pf.normal[k].cross(pf.force[k]);
      }
      mismatched += std::memcmp(f.data(), s.particles.force[i].data(), sizeof f) != 0;
      mismatched += std::memcmp(t.data(), s.particles.torque[i].data(), sizeof t) != 0;
    }
    std::printf("  %s: %zu pairs, %d apart\n", force_kernel_name(kernel), list.size(), apart);
    EXPECT_GT(apart, 100);  // idle packs were swept
    EXPECT_EQ(mismatched, 0) << force_kernel_name(kernel);
  }
  select_force_kernel(before);
}

// The DEM step's second half-kick done in the gather (evaluate_forces with kick factors) against
// the kick done after it, v + (h / m) F and w + (h / I) T: bitwise, with and without friction.
TEST(Engine, HalfKickInTheGatherIsTheKickAfterIt) {
  const Scene scene = small_scene(401, 1e6, 0.4);
  const State frictional = moving_packing(scene);
  State frictionless = frictional;
  frictionless.particles.angular_velocity.clear();
  frictionless.particles.torque.clear();
  frictionless.history = ContactHistory{};
  const double h = 0.5 * frictional.time_step;
  std::vector<double> factor;
  for (std::size_t a = 0; a < frictional.particles.size(); ++a) {
    factor.push_back(h / frictional.particles.mass[a]);
    factor.push_back(h / frictional.particles.inertia[a]);
  }
  const ForceKernel before = force_kernel();
  for (ForceKernel kernel : {ForceKernel::scalar, ForceKernel::avx2, ForceKernel::avx512}) {
    if (!force_kernel_supported(kernel)) continue;
    select_force_kernel(kernel);
    for (double mu : {0.4, 0.0}) {
      const HertzMindlin law = HertzMindlin::of(scene.material, mu);
      State kicked = mu > 0 ? frictional : frictionless, after = kicked;
      ForceWorkspace w1, w2;
      evaluate_forces(law, Mat3::Zero(), 2 * h, kicked, w1, PairForceOutput::filled, factor.data());
      evaluate_forces(law, Mat3::Zero(), 2 * h, after, w2);
      Particles& p = after.particles;
      for (std::size_t a = 0; a < p.size(); ++a) {
        p.velocity[a] += factor[2 * a] * p.force[a];
        if (mu > 0) p.angular_velocity[a] += factor[2 * a + 1] * p.torque[a];
      }
      EXPECT_TRUE(same_bits(kicked.particles.velocity, p.velocity)) << force_kernel_name(kernel) << " mu " << mu;
      EXPECT_TRUE(same_bits(kicked.particles.angular_velocity, p.angular_velocity)) << force_kernel_name(kernel);
      EXPECT_FALSE(same_bits(kicked.particles.velocity, (mu > 0 ? frictional : frictionless).particles.velocity));
    }
    // Spins without friction get no torque, so no kick from this routine.
    State spinning = frictional;
    ForceWorkspace w;
    EXPECT_THROW(evaluate_forces(HertzMindlin::of(scene.material, 0.0), Mat3::Zero(), 2 * h, spinning, w,
                                 PairForceOutput::filled, factor.data()),
                 std::logic_error);
  }
  select_force_kernel(before);
}

// Skipping the pair sweep's idle packs (EngineSettings::skip_idle_packs) changes no bit of the
// run: a compressing, frictional packing with a servoed cell, and then the same packing at rest,
// each run with and without skipping, for every kernel; and the skipping runs did skip.
TEST(Engine, SkippingIdlePacksChangesNoResult) {
  const Scene scene = small_scene(401, 1e6, 0.4);
  const ForceKernel before = force_kernel();
  for (ForceKernel kernel : {ForceKernel::scalar, ForceKernel::avx2, ForceKernel::avx512}) {
    if (!force_kernel_supported(kernel)) continue;
    select_force_kernel(kernel);
    std::vector<State> runs;
    std::int64_t skipped = 0;
    for (bool skip : {true, false}) {
      Engine made = make_engine(scene, generate_gas(scene));
      EngineSettings settings = made.settings();
      settings.skip_idle_packs = skip;
      Engine e(settings, made.state());
      advance(e, scene, 2500);  // compressing, the cell servoed
      State& s = e.mutable_state();  // then at rest, the cell held still
      for (auto& v : s.particles.velocity) v.setZero();
      for (auto& w : s.particles.angular_velocity) w.setZero();
      for (int k = 0; k < 500; ++k) e.step(Mat3::Zero());
      runs.push_back(e.state());
      if (skip) skipped = e.skipped_packs();
      else EXPECT_EQ(e.skipped_packs(), 0);
    }
    std::printf("  %s: %lld packs skipped\n", force_kernel_name(kernel), static_cast<long long>(skipped));
    EXPECT_GT(skipped, 1000) << force_kernel_name(kernel);
    expect_bitwise_equal(runs[0], runs[1]);
    EXPECT_TRUE(same_bits(runs[0].history.normal, runs[1].history.normal));
    EXPECT_TRUE(same_bits(runs[0].history.sliding, runs[1].history.sliding));
    EXPECT_TRUE(same_bits(runs[0].particles.torque, runs[1].particles.torque));
  }
  select_force_kernel(before);
}

TEST(Engine, StepsThenRestartThenStepsEqualsStraightRun) {
  const Scene scene = small_scene(400, 1e6, 0.4);
  Engine straight = make_engine(scene, generate_gas(scene));
  advance(straight, scene, 2000);
  const State halfway = straight.state();  // what a checkpoint holds
  advance(straight, scene, 2000);
  Engine resumed = make_engine(scene, halfway);
  advance(resumed, scene, 2000);
  ASSERT_GT(measure(straight.state()).n_contacts, 100);
  expect_bitwise_equal(straight.state(), resumed.state());
}

TEST(Engine, FrictionalStateWithoutSpinsStepsAsOneWithZeroSpins) {
  // A state with friction but no spin arrays (as a hand-made or older state may be): the step
  // gives it zero spins before it drifts, the same run as a state that had zero spins and torques.
  const Scene scene = small_scene(400, 1e6, 0.4);
  Engine e = make_engine(scene, generate_gas(scene));
  advance(e, scene, 500);
  State zero = e.state(), none = e.state();
  for (auto& w : zero.particles.angular_velocity) w.setZero();
  for (auto& t : zero.particles.torque) t.setZero();
  none.particles.angular_velocity.clear();
  none.particles.torque.clear();
  Engine a = make_engine(scene, zero), b = make_engine(scene, none);
  advance(a, scene, 200);
  advance(b, scene, 200);
  ASSERT_EQ(b.state().particles.angular_velocity.size(), b.state().particles.size());
  expect_bitwise_equal(a.state(), b.state());
}

TEST(Engine, FrictionlessSceneCarriesNoSpinsNoHistory) {
  const Scene scene = small_scene(200, 1e5, 0.0);
  Engine engine = make_engine(scene, generate_gas(scene));
  run_scene(scene, engine, {});
  EXPECT_TRUE(engine.state().particles.angular_velocity.empty());
  EXPECT_TRUE(engine.state().particles.torque.empty());
  EXPECT_TRUE(engine.state().history.empty());
  // The same packing with friction switched on gets both.
  engine.set_friction(0.4);
  engine.initialise_forces();
  EXPECT_EQ(engine.state().particles.angular_velocity.size(), engine.state().particles.size());
  EXPECT_EQ(engine.state().history.tangential_force.size(), engine.state().pairs.size());
}

TEST(Engine, TimeStepFollowsTheStiffestContact) {
  const Scene scene = small_scene(300, 1e6, 0.0);
  Engine engine = make_engine(scene, generate_gas(scene));
  run_scene(scene, engine, {});
  const State& s = engine.state();
  const HertzMindlin law = engine.law();
  double k_max = 0;
  for (std::size_t k = 0; k < s.pairs.size(); ++k)
    if (s.pair_forces.overlap[k] > 0)
      k_max = std::max(k_max, law.normal_stiffness(s.pair_forces.overlap[k], 0.5e-4));
  const double m = s.particles.mass[0];
  const double expected = s.fire.step_factor * 0.2 * std::sqrt(m / k_max);
  EXPECT_NEAR(s.time_step / expected, 1.0, 1e-12);
}
