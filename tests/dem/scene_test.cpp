// Bad scenes give a message naming the file, the line, the key and the value.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "libdem/protocol/scene.hpp"
#include "tests/dem/small_scene.hpp"

using namespace dem;
using ::testing::HasSubstr;

namespace {
std::string error_of(const std::string& text) {
  try {
    parse_scene(text, "bad.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "no error";
}
std::string replace(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}
}  // namespace

TEST(Scene, ShippedScenesParse) {
  for (const char* name : {"reference", "quick"}) {
    const Scene s = read_scene(std::string(GRANSTIFF_SOURCE_DIR) + "/data/scenes/" + name + ".toml");
    EXPECT_EQ(s.stages.size(), 4u);  // generate, compress, relax, triaxial
    EXPECT_DOUBLE_EQ(s.material.shear_modulus, 29e9);
    EXPECT_DOUBLE_EQ(s.diameter, 2e-4);
    EXPECT_DOUBLE_EQ(std::get<CompressStage>(s.stages[2]).friction, 0.4);
    EXPECT_DOUBLE_EQ(std::get<CompressStage>(s.stages[2]).pressure, 976e3);
  }
  EXPECT_EQ(read_scene(std::string(GRANSTIFF_SOURCE_DIR) + "/data/scenes/reference.toml").count, 10000);
}

TEST(Scene, UnknownKeyNamesFileLineKeyValue) {
  const std::string text = replace(small_scene_text(100, 1e5, 0.4), "poisson = 0.2\n", "poisson = 0.2\npoison = 3\n");
  const std::string e = error_of(text);
  EXPECT_THAT(e, HasSubstr("bad.toml:8"));
  EXPECT_THAT(e, HasSubstr("[material] poison = 3"));
  EXPECT_THAT(e, HasSubstr("not a known key"));
}

TEST(Scene, MissingKeyIsNamed) {
  const std::string e = error_of(replace(small_scene_text(100, 1e5, 0.4), "diameter = 2e-4\n", ""));
  EXPECT_THAT(e, HasSubstr("bad.toml"));
  EXPECT_THAT(e, HasSubstr("[particles] is missing the key diameter"));
}

TEST(Scene, OutOfRangeValueIsNamed) {
  const std::string e = error_of(replace(small_scene_text(100, 1e5, 0.4), "poisson = 0.2", "poisson = 0.7"));
  EXPECT_THAT(e, HasSubstr("bad.toml:7"));
  EXPECT_THAT(e, HasSubstr("poisson = 0.7"));
  EXPECT_THAT(e, HasSubstr("out of range"));
  EXPECT_THAT(error_of(replace(small_scene_text(100, 1e5, 0.4), "count = 100", "count = -5")),
              HasSubstr("[particles] count = -5 is out of range"));
  EXPECT_THAT(error_of(replace(small_scene_text(100, 1e5, 0.4), "count = 100", "count = \"many\"")),
              HasSubstr("count = \"many\" must be an integer"));
}

TEST(Scene, SyntaxErrorAndBadStageAreNamed) {
  EXPECT_THAT(error_of("[scene\nname = 1"), HasSubstr("bad.toml:1"));
  const std::string e = error_of(replace(small_scene_text(100, 1e5, 0.4), "kind = \"compress\"", "kind = \"squash\""));
  EXPECT_THAT(e, HasSubstr("kind = \"squash\" is not a stage kind"));
  EXPECT_THAT(error_of(replace(small_scene_text(100, 1e5, 0.4), "solid_fraction = 0.3", "solid_fraction = 0.6")),
              HasSubstr("solid_fraction = 0.6 is out of range"));
}

TEST(Scene, MissingFileIsNamed) {
  try {
    read_scene("/nonexistent/scene.toml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/scene.toml"));
  }
}

TEST(Scene, CheckpointLabelsArePlainFileNamesOfTheirOwn) {
  const std::string base = small_scene_text(100, 1e5, 0.4);
  for (const char* bad : {"../x", "/tmp/x", "a/b", ".hidden", "-x"})
    EXPECT_THAT(error_of(replace(base, "checkpoint = \"isotropic\"", std::string("checkpoint = \"") + bad + "\"")),
                HasSubstr("checkpoint = \"" + std::string(bad) + "\" must")) << bad;
  EXPECT_THAT(error_of(replace(base, "checkpoint = \"isotropic\"", "checkpoint = \"a\\u0000b\"")),
              HasSubstr("checkpoint = \"a\\x00b\" must be a plain file name"));
  for (const char* reserved : {"history", "restart"})
    EXPECT_THAT(error_of(replace(base, "checkpoint = \"isotropic\"", std::string("checkpoint = \"") + reserved + "\"")),
                HasSubstr("is the name of a file every run writes"));
  // Two stages writing one file: the relax stage's label repeats the compress stage's.
  EXPECT_THAT(error_of(replace(base, "checkpoint = \"isotropic\"", "checkpoint = \"compressed\"")),
              HasSubstr("#3 checkpoint writes compressed.h5, which an earlier stage writes too"));
  EXPECT_NO_THROW(parse_scene(replace(base, "checkpoint = \"isotropic\"", "checkpoint = \"iso_1.0-b\""), "ok.toml"));
}

// Two triaxial stages in one scene each write their own star points: the first the names the
// pipeline reads (star-<k>.h5), the second by default star-stage<n>-<k>.h5.
TEST(Scene, TwoTriaxialStagesWriteStarPointsOfTheirOwn) {
  const std::string triaxial = "[[stage]]\nkind = \"triaxial\"\nfriction = 0.4\nphi0 = 1.5e-3\nstar_points = [0.0, 0.1]\n";
  const Scene scene = parse_scene(small_scene_text(100, 1e5, 0.4) + triaxial + triaxial, "two.toml");
  const auto& first = std::get<TriaxialStage>(scene.stages[3]);
  const auto& second = std::get<TriaxialStage>(scene.stages[4]);
  EXPECT_EQ(first.checkpoint, "star");
  EXPECT_EQ(second.checkpoint, "star-stage5");
}

TEST(Scene, ValuesThatCannotWorkAreRefusedUpFront) {
  const std::string base = small_scene_text(100, 1e5, 0.4);
  EXPECT_THAT(error_of(replace(base, "time_step_safety = 0.2", "time_step_safety = 1")),
              HasSubstr("time_step_safety = 1 is out of range"));
  EXPECT_THAT(error_of(replace(small_scene_text(100, 1e5, 0.4, "local_damping"), "damping = 0.7", "damping = 0")),
              HasSubstr("damping = 0 is out of range"));
  EXPECT_THAT(error_of(replace(base, "unbalanced_force_ratio = 0.001000\ncheckpoint = \"isotropic\"",
                               "unbalanced_force_ratio = 1e-308\ncheckpoint = \"isotropic\"")),
              HasSubstr("unbalanced_force_ratio = 1e-308 is out of range"));
  EXPECT_THAT(error_of(replace(base, "shear_modulus = 29e9", "shear_modulus = 1e30")),
              HasSubstr("below what double precision resolves"));
  // Too many particles: the index width, then the memory (2^27 fits the indices, not 24 GB).
  EXPECT_THAT(error_of(replace(base, "count = 100", "count = 2147483648")), HasSubstr("count = 2147483648 is out of range"));
  EXPECT_THAT(error_of(replace(base, "count = 100", "count = 100000000")), HasSubstr("GB of memory; this machine has"));
}

TEST(Scene, AFileThatIsNotASceneIsRefusedWithoutReadingItAll) {
  try {
    read_scene("/dev/zero");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scene /dev/zero: larger than 1048576 bytes"));
  }
}
