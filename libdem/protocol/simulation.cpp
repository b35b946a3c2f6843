#include "libdem/protocol/simulation.hpp"

#include <chrono>
#include <filesystem>
#include <optional>

#include "libdem/io/atomic_file.hpp"
#include "libdem/io/history.hpp"
#include "libdem/io/text_file.hpp"
#include "libdem/protocol/resume_check.hpp"
#include "libdem/protocol/run_folder.hpp"
#include "libdem/protocol/stages.hpp"

namespace dem {

namespace fs = std::filesystem;

namespace {

CheckpointMeta meta_for(const Scene& scene, const std::string& label, const std::optional<StarPoint>& star = {}) {
  CheckpointMeta meta;
  meta.scene_text = scene.text;
  meta.scene_path = scene.path;
  meta.label = label;
  meta.material = scene.material;
  meta.star_point = star;
  return meta;
}

}  // namespace

SimulationResult simulate(const Scene& scene, const std::string& out_dir, const SimulationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path dir(out_dir);
  if (options.resume && !fs::is_directory(dir))
    throw std::runtime_error("--resume " + out_dir + ": no such run directory");
  fs::create_directories(dir);
  // Held to the end: a second run into the folder stops here, naming this process.
  const RunFolderLock lock(dir.string());
  claim_run_folder(dir.string(), scene.text, scene.path, options.resume, options.force,
                   options.resume ? "--resume" : "--out");
  const fs::path restart_path = dir / "restart.h5", history_path = dir / "history.h5";

  State initial;
  History history;
  // A killed run may have left temporaries of its atomic writes: litter, never read.
  remove_stale_temporaries(dir.string());
  // A run killed before its first restart checkpoint resumes from the beginning.
  const bool resume = options.resume && fs::exists(restart_path);
  if (resume) {
    Checkpoint c = read_checkpoint(restart_path.string());
    if (c.meta.scene_text != scene.text)
      throw std::runtime_error("--resume " + out_dir + ": the scene " + scene.path +
                               " differs from the one the run was started with (" + restart_path.string() +
                               " /parameters/scene)");
    check_restart_against_scene(c.state, scene, "--resume " + restart_path.string());
    initial = std::move(c.state);
    if (fs::exists(history_path)) {
      history = read_history(history_path.string());
      std::erase_if(history.rows, [&](const Observables& o) { return o.step > initial.step; });
    }
  } else {
    initial = generate_gas(scene);
    write_text_atomically((dir / "scene.toml").string(), scene.text);
  }
  const std::int64_t first_step = initial.step;
  Engine engine = make_engine(scene, std::move(initial));

  SimulationResult result;
  auto save_restart = [&](const State& state) {
    write_checkpoint(restart_path.string(), state, measure(state), meta_for(scene, "restart"));
    write_history(history_path.string(), history);
  };
  if (!resume) save_restart(engine.state());  // from now on --resume has a point to go back to
  RunHooks hooks;
  hooks.history_row = [&](const Observables& o) { history.append(o); };
  hooks.restart_checkpoint = save_restart;
  // A labelled checkpoint (a stage's end, or a star point), then the restart point beside it.
  auto save_labelled = [&](const State& state, const std::string& label, const std::optional<StarPoint>& star) {
    const fs::path path = dir / (label + ".h5");
    write_checkpoint(path.string(), state, measure(state), meta_for(scene, label, star));
    result.checkpoints.push_back(path.string());
    save_restart(state);
  };
  hooks.stage_checkpoint = [&](const State& state, const std::string& label) { save_labelled(state, label, {}); };
  hooks.star_checkpoint = [&](const State& state, const std::string& label, const StarPoint& star) {
    save_labelled(state, label, star);
  };
  hooks.progress = options.progress;
  hooks.stage_report = [&](const StageReport& r) { result.stages.push_back(r); };
  if (options.stop_at_step >= 0)
    hooks.stop = [&](const State& state) { return state.step >= options.stop_at_step; };
  result.finished = run_scene(scene, engine, hooks);
  save_restart(engine.state());

  result.final = measure(engine.state());
  result.steps = engine.state().step - first_step;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace dem
