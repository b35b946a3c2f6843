#pragma once
// Scenes: TOML files naming the material, the particles, the engine settings and a list of
// stages. Every key is checked: unknown keys, missing keys and out-of-range values are rejected
// with a message naming the file, the line, the key and the value.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "libdem/engine.hpp"

namespace dem {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A random non-overlapping gas in a cubic periodic cell.
struct GenerateStage {
  double solid_fraction = 0.3;
};

// Servo the three diagonal stresses to -pressure with the given friction, until equilibrium.
// A `relax` stage is the same with the pressure of the stage before it.
struct CompressStage {
  bool relax = false;
  double pressure = 0;                    // Pa
  double friction = 0;                    // mu during the stage
  double max_inertial_number = 1e-3;      // cap on the strain rate once contacts carry load
  double gas_strain_per_step = 1e-4;      // cap while the pressure is below 1% of the target
  double gain = 10.0;                     // servo gain (see ServoTargets)
  double unbalanced_force_ratio = 1e-4;   // equilibrium: mean |net force| / mean |contact force|
  double pressure_tolerance = 1e-3;       // and |p / target - 1|
  std::int64_t max_steps = 1000000;
  std::string checkpoint;                 // label of the checkpoint written at the end ("" none)
};

using Stage = std::variant<GenerateStage, CompressStage>;

struct Scene {
  std::string path, text;
  std::string name;
  std::uint64_t seed = 1;
  int threads = 0;  // 0: OpenMP's default
  Material material;
  std::int64_t count = 0;
  double diameter = 0;
  double dispersity = 0;  // radii uniform in R (1 +- dispersity)
  EngineSettings engine;
  std::int64_t checkpoint_interval = 0;  // steps between restart checkpoints (0: none)
  std::int64_t history_interval = 0;     // steps between history rows
  std::vector<Stage> stages;
};

Scene read_scene(const std::string& path);
Scene parse_scene(const std::string& text, const std::string& path);

}  // namespace dem
