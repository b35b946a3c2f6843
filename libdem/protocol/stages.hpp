#pragma once
// Runs a scene's stages on an engine, resumably: everything the loop decides depends only on
// the state (stage index, stage step, global step), so a run restarted from any checkpoint takes
// exactly the same steps as an uninterrupted one.
#include <functional>
#include <string>

#include "libdem/engine/engine.hpp"
#include "libdem/engine/observables.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libdem/protocol/scene.hpp"

namespace dem {

// The state after the `generate` stage: a random non-overlapping gas (random sequential
// addition in a cubic cell), at rest, with the pair list built and stage_index = 1.
State generate_gas(const Scene& scene);

// Where a stage's time went (this run's part of it, when resumed), for the run's summary.
struct StageReport {
  std::string kind;
  std::int64_t steps = 0;
  double seconds = 0;
  std::int64_t shear_steps = 0;  // triaxial: steps straining axially (the rest relax at star points)
  double shear_seconds = 0;
};

struct RunHooks {
  // A labelled checkpoint at the end of a stage (label from the scene).
  std::function<void(const State&, const std::string& label)> stage_checkpoint;
  // At each star point of a triaxial stage, labelled <checkpoint>-<index>; star_index has moved
  // on already, so resuming from it goes to the next star point.
  std::function<void(const State&, const std::string& label, const StarPoint&)> star_checkpoint;
  // Every scene.checkpoint_interval steps: the restart point.
  std::function<void(const State&)> restart_checkpoint;
  std::function<void(const Observables&)> history_row;
  // Progress in [0, 1] over the whole scene, with a one-line status.
  std::function<void(double fraction, const std::string& status)> progress;
  // At the end of each stage (also of a stage cut short by `stop`).
  std::function<void(const StageReport&)> stage_report;
  // Asked after every step; true stops the run there (run_scene then returns false).
  std::function<bool(const State&)> stop;
};

struct StageFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Engine settings of the scene, with the state's friction.
Engine make_engine(const Scene& scene, State state);

// The engine of a checkpoint's own scene (its /parameters/scene, read from `path`), continuing
// its state; with mu > 0 and not the state's, at friction mu: the same contact forces, the
// tangential ones re-capped at the new mu (what probes at another friction start from).
Engine engine_from_checkpoint(const Checkpoint& checkpoint, const std::string& path, double mu = 0);

// Runs from the state's stage_index / stage_step to the end of the scene; false if stopped early.
bool run_scene(const Scene& scene, Engine& engine, const RunHooks& hooks);

}  // namespace dem
