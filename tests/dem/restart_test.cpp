// n steps + checkpoint file + restart + n steps is bitwise the same as 2n steps, servo active.
#include <gtest/gtest.h>

#include <filesystem>

#include "libdem/io/checkpoint.hpp"
#include "libdem/protocol/simulation.hpp"
#include "tests/dem/engine_helpers.hpp"

using namespace dem;
namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(GRANSTIFF_BINARY_DIR) / "test-scratch" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
}  // namespace

TEST(Restart, ThroughACheckpointFileIsBitExact) {
  const Scene scene = small_scene(400, 1e6, 0.4);
  Engine straight = make_engine(scene, generate_gas(scene));
  advance(straight, scene, 1500);
  const fs::path file = scratch("restart-engine") / "halfway.h5";
  write_checkpoint(file.string(), straight.state(), measure(straight.state()), CheckpointMeta{});
  advance(straight, scene, 1500);

  Engine resumed = make_engine(scene, read_checkpoint(file.string()).state);
  advance(resumed, scene, 1500);
  ASSERT_GT(measure(straight.state()).n_contacts, 100);
  ASSERT_GT(straight.state().servo.strain_rate.norm(), 0.0);  // the servo was moving the cell
  expect_bitwise_equal(straight.state(), resumed.state());
}

// The whole scene, stopped in the middle of a stage and resumed with `simulate --resume`,
// ends in bitwise the same isotropic checkpoint as an uninterrupted run.
TEST(Restart, SimulateStoppedAndResumedMatchesUninterrupted) {
  const Scene scene = small_scene(300, 2e5, 0.4);
  const fs::path a = scratch("restart-straight"), b = scratch("restart-resumed");
  const SimulationResult straight = simulate(scene, a.string(), {});
  ASSERT_TRUE(straight.finished);
  const std::int64_t total = straight.final.step;
  ASSERT_GT(total, 1000);

  SimulationOptions stop;
  stop.stop_at_step = total / 2;
  EXPECT_FALSE(simulate(scene, b.string(), stop).finished);
  SimulationOptions resume;
  resume.resume = true;
  const SimulationResult rest = simulate(scene, b.string(), resume);
  ASSERT_TRUE(rest.finished);
  EXPECT_EQ(rest.steps, total - total / 2);

  const Checkpoint x = read_checkpoint((a / "isotropic.h5").string());
  const Checkpoint y = read_checkpoint((b / "isotropic.h5").string());
  expect_bitwise_equal(x.state, y.state);
  EXPECT_EQ(x.observables.pressure, y.observables.pressure);
}

TEST(Restart, ResumeWithAnotherSceneIsRefused) {
  const Scene scene = small_scene(300, 2e5, 0.4);
  const fs::path dir = scratch("restart-other-scene");
  SimulationOptions stop;
  stop.stop_at_step = 200;
  simulate(scene, dir.string(), stop);
  SimulationOptions resume;
  resume.resume = true;
  try {
    simulate(small_scene(300, 3e5, 0.4), dir.string(), resume);
    FAIL() << "resumed with a different scene";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("differs"), std::string::npos) << e.what();
  }
}
