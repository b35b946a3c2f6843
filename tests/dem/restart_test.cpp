// n steps + checkpoint file + restart + n steps is bitwise the same as 2n steps, servo active.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <tuple>

#include "libdem/io/atomic_file.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libdem/io/text_file.hpp"
#include "libdem/protocol/run_folder.hpp"
#include "libdem/protocol/simulation.hpp"
#include "tests/dem/engine_helpers.hpp"

using namespace dem;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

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
namespace {
// The tiny triaxial scene stopped 400 steps before its end (past its second star point), once
// for the tests that edit its restart.
const Scene& tiny_triaxial() {
  static const Scene scene = read_scene(std::string(GRANSTIFF_SOURCE_DIR) + "/tests/cli/tiny_triaxial.toml");
  return scene;
}
// Each test runs in a process of its own (ctest runs them side by side): folders named by the test.
const fs::path& stopped_in_the_triaxial_stage() {
  static const fs::path dir = [] {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    const fs::path straight_dir = scratch("restart-tiny-straight-" + test);
    const SimulationResult straight = simulate(tiny_triaxial(), straight_dir.string(), {});
    EXPECT_TRUE(straight.finished);
    const fs::path stopped_dir = scratch("restart-tiny-stopped-" + test);
    SimulationOptions stop;
    stop.stop_at_step = straight.final.step - 400;
    EXPECT_FALSE(simulate(tiny_triaxial(), stopped_dir.string(), stop).finished);
    return stopped_dir;
  }();
  return dir;
}
}  // namespace

TEST(Restart, EveryDocumentedOptionalFormResumes) {
  const Scene& scene = tiny_triaxial();
  const fs::path stopped_dir = stopped_in_the_triaxial_stage();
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

// ---- run folders: owned and locked -----------------------------------------------------------

namespace {
std::string refusal(const Scene& scene, const fs::path& dir, const SimulationOptions& options) {
  try {
    simulate(scene, dir.string(), options);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
SimulationOptions stopped_at(std::int64_t step) {
  SimulationOptions o;
  o.stop_at_step = step;
  return o;
}
}  // namespace

TEST(RunFolder, OutOverAnotherScenesRunIsRefusedUnlessForced) {
  const fs::path dir = scratch("run-folder-other-scene");
  simulate(small_scene(300, 2e5, 0.4), dir.string(), stopped_at(100));
  const std::string before = read_text((dir / "scene.toml").string());
  const Scene other = small_scene(300, 3e5, 0.4);
  EXPECT_THAT(refusal(other, dir, stopped_at(100)), HasSubstr("holds the run of another scene"));
  EXPECT_EQ(read_text((dir / "scene.toml").string()), before);  // nothing touched
  SimulationOptions force = stopped_at(100);
  force.force = true;
  EXPECT_EQ(refusal(other, dir, force), "");
  EXPECT_EQ(read_text((dir / "scene.toml").string()), other.text);
  // The same scene again owns it: no --force needed.
  EXPECT_EQ(refusal(other, dir, stopped_at(100)), "");
}

TEST(RunFolder, FolderThatIsNotARunIsRefusedAndKept) {
  const Scene scene = small_scene(300, 2e5, 0.4);
  const fs::path dir = scratch("run-folder-not-a-run");
  write_text_atomically((dir / "thesis.tex").string(), "mine");
  EXPECT_THAT(refusal(scene, dir, stopped_at(100)), HasSubstr("is not a granstiff run"));
  SimulationOptions resume = stopped_at(100);
  resume.resume = true;
  EXPECT_THAT(refusal(scene, dir, resume), HasSubstr("is not a granstiff run"));
  EXPECT_FALSE(fs::exists(dir / "restart.h5"));
  SimulationOptions force = stopped_at(100);
  force.force = true;
  EXPECT_EQ(refusal(scene, dir, force), "");
  EXPECT_EQ(read_text((dir / "thesis.tex").string()), "mine");
  EXPECT_TRUE(fs::exists(dir / "restart.h5"));
}

TEST(RunFolder, ResumeIntoAnEmptyFolderStartsFromTheBeginning) {
  // What a run killed before it wrote anything leaves.
  const Scene scene = small_scene(300, 2e5, 0.4);
  const fs::path dir = scratch("run-folder-empty");
  SimulationOptions resume = stopped_at(100);
  resume.resume = true;
  EXPECT_EQ(refusal(scene, dir, resume), "");
  EXPECT_EQ(read_checkpoint((dir / "restart.h5").string()).state.step, 100);
}

TEST(RunFolder, SecondRunIntoALockedFolderIsRefused) {
  const Scene scene = small_scene(300, 2e5, 0.4);
  const fs::path dir = scratch("run-folder-locked");
  {
    const RunFolderLock held(dir.string());
    EXPECT_THAT(refusal(scene, dir, stopped_at(100)),
                HasSubstr("is in use by process " + std::to_string(::getpid())));
    EXPECT_FALSE(fs::exists(dir / "restart.h5"));
  }
  EXPECT_FALSE(fs::exists(dir / run_lock_name));  // let go
  // A lock file a killed run left (its pid gone, no lock held) is taken over.
  write_text_atomically((dir / run_lock_name).string(), "999999999\n");
  EXPECT_EQ(refusal(scene, dir, stopped_at(100)), "");
  EXPECT_FALSE(fs::exists(dir / run_lock_name));
}

// A restart whose fields were edited into values a run cannot reach: refused on --resume with
// the field and the reason, not resumed into a mislabelled or endless run.
TEST(Restart, EditedRestartFieldsAreCrossChecked) {
  const Scene& scene = tiny_triaxial();
  const fs::path stopped_dir = stopped_in_the_triaxial_stage();
  const Checkpoint base = read_checkpoint((stopped_dir / "restart.h5").string());
  const auto& stage = std::get<TriaxialStage>(scene.stages.back());
  const Mat3& e = base.state.strain;
  const double g = -(e(2, 2) - 0.5 * (e(0, 0) + e(1, 1))) / 2.0 / stage.phi0;
  const std::int64_t k = base.state.star_index;
  ASSERT_GE(k, 1);
  ASSERT_LT(k, 3);
  // One star point more or fewer than the strain (and servo/mode) say.
  ASSERT_GT(g, stage.star_points[static_cast<std::size_t>(k - 1)] + 0.05);
  const std::vector<std::tuple<std::string, std::function<void(State&)>, std::string>> edits = {
      {"star ahead", [k](State& s) { s.star_index = k + 1; },
       "star_index is " + std::to_string(k + 1) + " but the strain gives"},
      {"star behind", [k](State& s) { s.star_index = k - 1; }, "past star point " + std::to_string(k - 1)},
      {"star out of range", [](State& s) { s.star_index = 9; }, "star_index is 9, out of range [0, 3]"},
      {"stage out of range", [](State& s) { s.stage_index = 7; }, "stage_index is 7, out of range [1, 4]"},
      {"far position", [](State& s) { s.particles.position[5].x() = 1e300; }, "particles/position row 5 has s1 = 1e+300"},
      {"fire alpha", [](State& s) { s.fire.alpha = 5; }, "fire/alpha is 5"},
      {"fire step factor", [](State& s) { s.fire.step_factor = 1e30; }, "fire/step_factor is 1e+30"},
      {"step near overflow", [](State& s) { s.step = std::numeric_limits<std::int64_t>::max() - 5; },
       "step is 9223372036854775802, beyond any run"},
      {"tiny mass", [](State& s) { s.particles.mass[3] = 1e-300; }, "particles/mass row 3 is 1e-300 kg, expected"},
      {"other radius", [](State& s) { s.particles.radius[4] *= 1.5; }, "particles/radius row 4"},
  };
  std::cout << "  restart at gamma/Phi0 = " << g << ", star_index " << k << ", servo/mode "
            << base.state.servo.mode << "\n";
  for (const auto& [name, edit, expected] : edits) {
    SCOPED_TRACE(name);
    const fs::path dir = scratch("restart-edited");
    fs::copy(stopped_dir, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    State s = base.state;
    edit(s);
    write_checkpoint((dir / "restart.h5").string(), s, base.observables, base.meta);
    SimulationOptions resume;
    resume.resume = true;
    const std::string why = refusal(scene, dir, resume);
    EXPECT_THAT(why, HasSubstr("--resume " + (dir / "restart.h5").string() + ": /parameters/restart/"));
    EXPECT_THAT(why, HasSubstr(expected));
  }
}

// A time step the up-front checks let through (s = 0.49 < 0.5, FIRE allowed to lengthen it 10x)
// but unstable once contacts form: the run is stopped as diverged within a few hundred steps of
// the blow-up, not run for a minute to max_steps.
TEST(Restart, DivergingRunIsStoppedWithTheReason) {
  std::string text = small_scene_text(300, 2e5, 0.0);
  text.replace(text.find("time_step_safety = 0.2"), 22, "time_step_safety = 0.49\nfire_max_step_factor = 10");
  const Scene scene = parse_scene(text, "unstable.toml");
  const std::string why = refusal(scene, scratch("restart-diverging"), {});
  std::cout << "  " << why << "\n";
  EXPECT_THAT(why, HasSubstr("unstable.toml: the run diverged at step"));
  EXPECT_THAT(why, HasSubstr("time_step_safety"));
  const auto at = why.find("diverged at step ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_LT(std::stoll(why.substr(at + 17)), 5000);
}
