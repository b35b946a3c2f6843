// granstiff simulate SCENE --out DIR | --resume DIR
#include <omp.h>

#include <cstdio>

#include "apps/commands.hpp"
#include "apps/progress.hpp"
#include "libdem/protocol/simulation.hpp"

namespace granstiff {

void register_simulate(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "simulate",
      "Run a scene (TOML): generate a gas, compress it, relax it; write the checkpoints the scene "
      "names, a restart checkpoint and the history of observables into a directory.");
  struct Options {
    std::string scene, out, resume;
    int threads = 0;
    bool force = false;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("scene", opt->scene, "Scene file (TOML), e.g. data/scenes/quick.toml")->required();
  auto* out = cmd->add_option("--out", opt->out, "Output directory (created if missing)");
  auto* resume = cmd->add_option("--resume", opt->resume,
                                 "Continue the run in this directory from its restart checkpoint");
  out->excludes(resume);
  auto* force = cmd->add_flag("--force", opt->force,
                              "Run into an --out folder that holds another scene's run or files that are not a run "
                              "(they are kept; the run's own files are overwritten)");
  force->excludes(resume);
  cmd->add_option("--threads", opt->threads, "OpenMP threads (default: the scene's, else all cores)");
  cmd->callback([opt] {
    if (opt->out.empty() && opt->resume.empty()) throw CLI::RequiredError("--out or --resume");
    const dem::Scene scene = dem::read_scene(opt->scene);
    const int threads = opt->threads > 0 ? opt->threads : scene.threads;
    if (threads > 0) omp_set_num_threads(threads);
    dem::SimulationOptions options;
    options.resume = !opt->resume.empty();
    options.force = opt->force;
    ProgressBar bar;
    options.progress = [&bar](double f, const std::string& s) { bar.update(f, s); };
    const std::string dir = options.resume ? opt->resume : opt->out;
    const dem::SimulationResult r = dem::simulate(scene, dir, options);
    bar.finish();
    for (const auto& st : r.stages) {
      std::printf("  stage %-9s %8lld steps %8.1f s", st.kind.c_str(), static_cast<long long>(st.steps), st.seconds);
      if (st.kind == "triaxial")
        std::printf("  (straining %lld steps %.1f s; relaxing at star points %lld steps %.1f s)",
                    static_cast<long long>(st.shear_steps), st.shear_seconds,
                    static_cast<long long>(st.steps - st.shear_steps), st.seconds - st.shear_seconds);
      std::printf("\n");
    }
    const dem::Observables& o = r.final;
    std::printf("scene %s: %lld steps in %.1f s (%d threads)\n", scene.name.c_str(),
                static_cast<long long>(r.steps), r.seconds, omp_get_max_threads());
    std::printf("final: p = %.1f kPa, q = %.1f kPa, phi = %.4f, k = %.3f (no rattlers %.3f, %lld rattlers), "
                "unbalanced force ratio %.2e\n",
                o.pressure / 1e3, o.q / 1e3, o.solid_fraction, o.coordination, o.coordination_no_rattlers,
                static_cast<long long>(o.n_rattlers), o.unbalanced_force_ratio);
    for (const auto& c : r.checkpoints) std::printf("checkpoint: %s\n", c.c_str());
    std::printf("restart: %s/restart.h5, history: %s/history.h5\n", dir.c_str(), dir.c_str());
  });
}

}  // namespace granstiff
