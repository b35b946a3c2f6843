#pragma once
// Shared by the engine and restart tests: stepping the compress stage by hand, bitwise compares.
#include <gtest/gtest.h>

#include <cstring>

#include "libdem/engine/engine.hpp"
#include "libdem/protocol/stages.hpp"
#include "tests/dem/small_scene.hpp"

namespace dem {

// Runs `steps` steps of the scene's compress stage from the gas (servo active throughout).
inline void advance(Engine& engine, const Scene& scene, std::int64_t steps) {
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

inline void expect_bitwise_equal(const State& a, const State& b) {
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


}  // namespace dem
