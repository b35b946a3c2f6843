// granstiff plot RUN_DIR [--out DIR]: the path figures of a triaxial run, drawn by
// plot_run.py (matplotlib and h5py, with the Python find_python finds). The script is copied next
// to the granstiff binary at build time.
#include <unistd.h>

#include <filesystem>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/python_script.hpp"

namespace granstiff {

void register_plot(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "plot",
      "Draw a triaxial run's path as PNG files: q, q_N, q_T, k and p against gamma/Phi0 with the star "
      "points marked, and the inertial number / kinetic-to-elastic energy ratio along it.");
  struct Options {
    std::string run, out;
    double phi0 = 0;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("run_dir", opt->run, "Run directory written by `granstiff simulate`")->required();
  cmd->add_option("--out", opt->out, "Folder for the PNG files (default: the run directory)");
  cmd->add_option("--phi0", opt->phi0, "Phi0 of the strain axis, for a run that has no star point yet "
                                       "(a star point's own Phi0 is used otherwise)")
      ->check(CLI::PositiveNumber);
  cmd->callback([opt] {
    const std::string script = script_next_to_binary("granstiff_plot_run.py", "plot").string();
    const std::string python = find_python("plot");
    std::vector<std::string> args = {python, script, opt->run};
    if (!opt->out.empty()) args.insert(args.end(), {"--out", opt->out});
    if (opt->phi0 > 0) {
      std::ostringstream phi0;
      phi0 << std::setprecision(17) << opt->phi0;
      args.insert(args.end(), {"--phi0", phi0.str()});
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(python.c_str(), argv.data());  // the script's exit status is granstiff's
    throw std::runtime_error("plot: cannot run " + python + " " + script);
  });
}

}  // namespace granstiff
