#pragma once
// Scenes: TOML files naming the material, the particles, the engine settings and a list of
// stages. Every key is checked: unknown keys, missing keys and out-of-range values are rejected
// with a message naming the file, the line, the key and the value.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "libdem/engine/engine.hpp"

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

// Constant-pressure triaxial test from the state before it (the isotropic state, where its
// strains start): axis 3 compressed by a fixed strain per step, the lateral stresses servoed so
// that the mean pressure stays `pressure`; at each star point (gamma / Phi0 values) the
// straining stops, the packing relaxes to a tight equilibrium and a checkpoint is written.
// The stage ends at the last star point.
struct TriaxialStage {
  double pressure = 0;                  // Pa, the mean pressure held
  double friction = 0;                  // mu during the test
  double strain_per_step = 1e-6;        // |d eps33| per stiffness time step (FIRE's larger steps strain more)
  double lateral_gain = 50;             // servo gain on the lateral stresses (see ServoTargets)
  double lateral_rate_factor = 5;       // cap of the lateral strain rate / the axial one
  double phi0 = 3.81e-3;                // the paper's Phi0, for gamma / Phi0
  std::vector<double> star_points;      // gamma / Phi0, ascending
  double star_unbalanced_force_ratio = 1e-5;
  double star_stress_tolerance = 1e-3;  // |sigma_aa / target - 1| at a star point
  std::int64_t max_steps = 10000000;     // steps allowed for the whole stage
  std::string checkpoint = "star";      // star point k is written as <checkpoint>-<k>
};

using Stage = std::variant<GenerateStage, CompressStage, TriaxialStage>;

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
