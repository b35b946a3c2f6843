#include "libdem/simulation.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>

#include "libdem/history.hpp"
#include "libdem/stages.hpp"

namespace dem {

namespace fs = std::filesystem;

namespace {

CheckpointMeta meta_for(const Scene& scene, const State& state, const std::string& label) {
  CheckpointMeta meta;
  meta.scene_text = scene.text;
  meta.scene_path = scene.path;
  meta.label = label;
  meta.material = scene.material;
  (void)state;
  return meta;
}

void write_text_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

}  // namespace

SimulationResult simulate(const Scene& scene, const std::string& out_dir, const SimulationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path dir(out_dir);
  fs::create_directories(dir);
  const fs::path restart_path = dir / "restart.h5", history_path = dir / "history.h5";

  State initial;
  History history;
  if (options.resume) {
    if (!fs::exists(restart_path))
      throw std::runtime_error("--resume " + out_dir + ": no restart checkpoint " + restart_path.string());
    Checkpoint c = read_checkpoint(restart_path.string());
    if (c.meta.scene_text != scene.text)
      throw std::runtime_error("--resume " + out_dir + ": the scene " + scene.path +
                               " differs from the one the run was started with (" + restart_path.string() +
                               " /parameters/scene)");
    initial = std::move(c.state);
    if (fs::exists(history_path)) {
      history = read_history(history_path.string());
      std::erase_if(history.rows, [&](const Observables& o) { return o.step > initial.step; });
    }
  } else {
    initial = generate_gas(scene);
    write_text_atomically(dir / "scene.toml", scene.text);
  }
  const std::int64_t first_step = initial.step;
  Engine engine = make_engine(scene, std::move(initial));

  SimulationResult result;
  auto save_restart = [&](const State& state) {
    write_checkpoint(restart_path.string(), state, measure(state), meta_for(scene, state, "restart"));
    write_history(history_path.string(), history);
  };
  RunHooks hooks;
  hooks.history_row = [&](const Observables& o) { history.append(o); };
  hooks.restart_checkpoint = save_restart;
  hooks.stage_checkpoint = [&](const State& state, const std::string& label) {
    const fs::path path = dir / (label + ".h5");
    write_checkpoint(path.string(), state, measure(state), meta_for(scene, state, label));
    result.checkpoints.push_back(path.string());
    save_restart(state);
  };
  hooks.progress = options.progress;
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
