// granstiff: the incremental stiffness of stressed granular packings.
#include "apps/version.hpp"
#include <cstdio>
#include <exception>

#include "apps/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "granstiff: measures the incremental stiffness tensor A_ijkl of stressed granular packings.\n"
      "simulate a scene (DEM) -> checkpoints; inspect a checkpoint; solve its contact network; probe it by DEM;\n"
      "plot a run's path; pipeline: all of it for every star point, with a report."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(GRANSTIFF_VERSION_STRING));
  granstiff::register_simulate(app);
  granstiff::register_inspect(app);
  granstiff::register_solve(app);
  granstiff::register_plot(app);
  granstiff::register_probe(app);
  granstiff::register_pipeline(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granstiff: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
