// n steps + checkpoint file + restart + n steps is bitwise the same as 2n steps, servo active.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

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

// Every optional form docs/checkpoint.md allows (0 rows) resumes: a restart in the middle of the
// triaxial stage (friction, spins, history) with each optional array emptied runs to the end.
TEST(Restart, EveryDocumentedOptionalFormResumes) {
  const Scene scene = read_scene(std::string(GRANSTIFF_SOURCE_DIR) + "/tests/cli/tiny_triaxial.toml");
  const fs::path straight_dir = scratch("restart-optional-straight");
  const SimulationResult straight = simulate(scene, straight_dir.string(), {});
  ASSERT_TRUE(straight.finished);
  const fs::path stopped_dir = scratch("restart-optional-stopped");
  SimulationOptions stop;
  stop.stop_at_step = straight.final.step - 400;
  ASSERT_FALSE(simulate(scene, stopped_dir.string(), stop).finished);
  const Checkpoint base = read_checkpoint((stopped_dir / "restart.h5").string());
  ASSERT_GT(base.state.friction, 0.0);
  ASSERT_GT(base.state.pairs.size(), 0u);
  ASSERT_TRUE(base.state.particles.rotates());
  ASSERT_FALSE(base.state.history.empty());
  ASSERT_EQ(base.state.stage_index, static_cast<std::int64_t>(scene.stages.size()) - 1);

  const std::vector<std::pair<std::string, std::function<void(State&)>>> forms = {
      {"adjacency", [](State& s) { s.pairs.adjacency_offset.clear(), s.pairs.adjacency.clear(); }},
      {"position_at_build", [](State& s) { s.pairs.position_at_build.clear(); }},
      {"spins", [](State& s) { s.particles.angular_velocity.clear(), s.particles.torque.clear(); }},
      {"history", [](State& s) { s.history = ContactHistory{}; }},
      {"pair_forces", [](State& s) { s.pair_forces = PairForces{}; }},
  };
  for (const auto& [name, empty] : forms) {
    SCOPED_TRACE(name);
    const fs::path dir = scratch("restart-optional-" + name);
    fs::copy(stopped_dir, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    State s = base.state;
    empty(s);
    write_checkpoint((dir / "restart.h5").string(), s, base.observables, base.meta);
    SimulationOptions resume;
    resume.resume = true;
    const SimulationResult r = simulate(scene, dir.string(), resume);
    EXPECT_TRUE(r.finished);
    EXPECT_TRUE(fs::exists(dir / "star-2.h5"));
    EXPECT_GT(r.steps, 0);
  }
}
