// The triaxial stage on the quick scene (1,000 spheres, 976 kPa, mu = 0.4): the servo holds the
// mean pressure along the path, q rises through the small-strain regime, and every star point
// is written with metadata that agrees with its own observables and the scene.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "libdem/io/checkpoint.hpp"
#include "libdem/io/history.hpp"
#include "libdem/protocol/simulation.hpp"
#include "libdem/protocol/stages.hpp"
#include "tests/dem/engine_helpers.hpp"

using namespace dem;
namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

const std::string quick = std::string(GRANSTIFF_SOURCE_DIR) + "/data/scenes/quick.toml";

std::string scene_error(const std::string& text) {
  try {
    parse_scene(text, "bad.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Triaxial, QuickScenePressureHeldAndStarPointsWritten) {
  const Scene scene = read_scene(quick);
  const auto& stage = std::get<TriaxialStage>(scene.stages.back());
  const fs::path dir = fs::path(GRANSTIFF_BINARY_DIR) / "test-scratch" / "triaxial-quick";
  fs::remove_all(dir);
  const SimulationResult r = simulate(scene, dir.string(), {});
  ASSERT_TRUE(r.finished);
  const double p = stage.pressure;

  std::int64_t previous_step = -1;
  double previous_q = -std::numeric_limits<double>::infinity();
  std::vector<std::int64_t> star_steps;
  for (std::size_t k = 0; k < stage.star_points.size(); ++k) {
    SCOPED_TRACE(k);
    const Checkpoint c = read_checkpoint((dir / ("star-" + std::to_string(k) + ".h5")).string());
    ASSERT_TRUE(c.meta.star_point.has_value());
    const StarPoint& sp = *c.meta.star_point;
    EXPECT_EQ(sp.index, static_cast<std::int64_t>(k));
    EXPECT_EQ(c.meta.label, "star-" + std::to_string(k));
    EXPECT_GT(c.state.step, previous_step);
    previous_step = c.state.step;
    star_steps.push_back(c.state.step);
    // Reached (not before) and not overshot by more than a few steps' strain.
    EXPECT_GE(sp.gamma_over_phi0, stage.star_points[k] - 1e-3);
    EXPECT_LT(sp.gamma_over_phi0, stage.star_points[k] + 5e-3);
    EXPECT_DOUBLE_EQ(sp.gamma, c.observables.shear_strain);
    EXPECT_DOUBLE_EQ(sp.gamma_over_phi0, sp.gamma / stage.phi0);
    EXPECT_EQ(sp.phi0, stage.phi0);
    EXPECT_EQ(sp.pressure, c.observables.pressure);
    EXPECT_EQ(sp.q, c.observables.q);
    EXPECT_GT(sp.phi0_overlaps, 1e-3);  // 3 <delta>/<d>: measured 2.8e-3 against the paper's 3.81e-3
    EXPECT_LT(sp.phi0_overlaps, 1e-2);
    // The tight equilibrium of a star point: lateral stresses within 0.1% of their target.
    const Mat3& s = c.observables.stress;
    const double lateral = 0.5 * (-3 * p - s(2, 2));
    EXPECT_LT(std::abs(s(0, 0) / lateral - 1), stage.star_stress_tolerance);
    EXPECT_LT(std::abs(s(1, 1) / lateral - 1), stage.star_stress_tolerance);
    EXPECT_LT(std::abs(sp.pressure / p - 1), stage.star_stress_tolerance);
    EXPECT_LE(c.observables.unbalanced_force_ratio, stage.star_unbalanced_force_ratio);
    // q rises through the small-strain regime (gamma/Phi0 <= 0.5).
    if (stage.star_points[k] <= 0.5) {
      EXPECT_GT(sp.q, previous_q);
      previous_q = sp.q;
    }
  }
  EXPECT_LT(std::abs(read_checkpoint((dir / "star-0.h5").string()).meta.star_point->q), 1e-3 * p);

  // Along the whole path (every history row of the triaxial stage) the servo holds p to 1%,
  // the inertial number stays small, and strains start at the isotropic state.
  const History h = read_history((dir / "history.h5").string());
  int rows = 0;
  double worst = 0, worst_inertial = 0;
  for (const Observables& o : h.rows) {
    if (o.step <= star_steps.front()) continue;
    ++rows;
    worst = std::max(worst, std::abs(o.pressure / p - 1));
    worst_inertial = std::max(worst_inertial, o.inertial_number);
  }
  std::printf("  %d rows along the path: max |p/p0 - 1| = %.2e, max inertial number %.1e\n", rows, worst, worst_inertial);
  EXPECT_GT(rows, 20);
  EXPECT_LT(worst, 1e-2);
  EXPECT_LT(worst_inertial, 2e-3);
  EXPECT_GT(worst_inertial, 0.0);
}

TEST(Triaxial, BadStarPointsAndStageOrderAreNamed) {
  std::ifstream in(quick);
  std::stringstream text;
  text << in.rdbuf();
  const std::string good = text.str();
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  EXPECT_THAT(scene_error(replaced("[0.0, 0.05, 0.1,", "[0.0, 0.1, 0.05,")), HasSubstr("star_points = 0.05 must be strictly ascending"));
  EXPECT_THAT(scene_error(replaced("star_points = [0.0, 0.05", "star_points = [-1.0, 0.05")), HasSubstr("out of range"));
  EXPECT_THAT(scene_error(replaced("phi0 = 3.81e-3", "phi0 = 0")), HasSubstr("phi0 = 0 is out of range"));
  EXPECT_THAT(scene_error(replaced("star_points = [0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0]", "star_points = []")),
              HasSubstr("star_points must be a non-empty array"));
  // A triaxial stage needs an isotropic state (a compress stage) before it.
  const std::string head = good.substr(0, good.find("[[stage]]\nkind = \"compress\""));
  const std::string tail = good.substr(good.find("[[stage]]\nkind = \"triaxial\""));
  EXPECT_THAT(scene_error(head + tail), HasSubstr("needs a compress stage before it"));
}

// A star point at gamma = 0 is reached at the stage's first step, so its checkpoint (and the
// restart written with it) has stage_step 0: resuming from it must not set the stage up again.
// (It did once: the kill -9 test caught it about one run in ten.)
TEST(Triaxial, ResumeFromTheFirstStarPointIsBitExact) {
  const Scene scene = read_scene(std::string(GRANSTIFF_SOURCE_DIR) + "/tests/cli/tiny_triaxial.toml");
  ASSERT_EQ(std::get<TriaxialStage>(scene.stages.back()).star_points.front(), 0.0);
  const fs::path file = fs::path(GRANSTIFF_BINARY_DIR) / "test-scratch" / "triaxial-star0.h5";
  fs::create_directories(file.parent_path());
  Engine straight = make_engine(scene, generate_gas(scene));
  RunHooks hooks;
  std::int64_t star0_stage_step = -1;
  hooks.star_checkpoint = [&](const State& s, const std::string& label, const StarPoint&) {
    if (label != "star-0") return;
    star0_stage_step = s.stage_step;
    write_checkpoint(file.string(), s, measure(s), CheckpointMeta{});
  };
  ASSERT_TRUE(run_scene(scene, straight, hooks));
  EXPECT_EQ(star0_stage_step, 0);
  Engine resumed = make_engine(scene, read_checkpoint(file.string()).state);
  ASSERT_TRUE(run_scene(scene, resumed, {}));
  EXPECT_EQ(straight.state().step, resumed.state().step);
  expect_bitwise_equal(straight.state(), resumed.state());
}
