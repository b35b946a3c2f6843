// The engine: servo, determinism, restart, and paying only for the effects a scene calls for.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "libdem/observables.hpp"
#include "libdem/reduce.hpp"
#include "libdem/stages.hpp"
#include "tests/dem/small_scene.hpp"

using namespace dem;

namespace {

// Runs `steps` steps of the scene's compress stage from the gas (servo active throughout).
void advance(Engine& engine, const Scene& scene, std::int64_t steps) {
  const auto& stage = std::get<CompressStage>(scene.stages[1]);
  if (engine.state().stage_step == 0) {
    engine.set_friction(0.4);  // friction on, so spins and history are exercised too
    engine.initialise_forces();
  }
  ServoTargets servo;
  servo.stress = Vec3::Constant(-stage.pressure);
  servo.max_strain_rate = 2e4;
  for (std::int64_t k = 0; k < steps; ++k) engine.step(servo);
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_bitwise_equal(const State& a, const State& b) {
  EXPECT_TRUE(same_bits(a.particles.position, b.particles.position));
  EXPECT_TRUE(same_bits(a.particles.velocity, b.particles.velocity));
  EXPECT_TRUE(same_bits(a.particles.angular_velocity, b.particles.angular_velocity));
  EXPECT_TRUE(same_bits(a.particles.force, b.particles.force));
  EXPECT_TRUE(same_bits(a.history.tangential_force, b.history.tangential_force));
  EXPECT_TRUE(same_bits(a.pair_forces.force, b.pair_forces.force));
  EXPECT_EQ(std::memcmp(a.cell.H.data(), b.cell.H.data(), sizeof(double) * 9), 0);
  EXPECT_EQ(a.time_step, b.time_step);
  EXPECT_EQ(a.step, b.step);
}

}  // namespace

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
