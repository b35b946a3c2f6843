#pragma once
// A scene run into a directory: DIR/<label>.h5 at the stages that name a checkpoint,
// DIR/restart.h5 (always the latest restart point), DIR/history.h5, DIR/scene.toml, and the
// folder's marker and lock (run_folder.hpp).
#include <functional>
#include <string>

#include "libdem/io/checkpoint.hpp"
#include "libdem/protocol/scene.hpp"
#include "libdem/protocol/stages.hpp"

namespace dem {

struct SimulationOptions {
  bool resume = false;  // continue from DIR/restart.h5
  // Run into a folder that holds another scene's run or files that are not a run (its files
  // are kept; the run's own are overwritten as it goes). Never for a resume.
  bool force = false;
  std::function<void(double fraction, const std::string& status)> progress;
  std::int64_t stop_at_step = -1;  // >= 0: stop (with a restart checkpoint) at this global step
};

struct SimulationResult {
  Observables final;
  std::vector<std::string> checkpoints;  // paths of the labelled checkpoints written this run
  bool finished = false;  // false: stopped at stop_at_step; resume to continue
  double seconds = 0;
  std::int64_t steps = 0;  // steps taken by this run (not counting those before a resume)
  std::vector<StageReport> stages;  // this run's stages, in order
};

SimulationResult simulate(const Scene& scene, const std::string& out_dir, const SimulationOptions& options);

}  // namespace dem
