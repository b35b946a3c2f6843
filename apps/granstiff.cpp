// granstiff: the incremental stiffness of stressed granular packings.
// Exit status (docs/cli.md): 0 done, 1 the work failed (input, files, numerics), 2 the command line was wrong.
#include "apps/version.hpp"
#include <cstdio>
#include <exception>
#include <string>

#include "apps/commands.hpp"
#include "apps/nearest_name.hpp"

namespace {

constexpr int kFailed = 1, kUsage = 2;

// A first argument that is neither an option nor a subcommand: name the nearest subcommand.
bool refuse_unknown_subcommand(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  const std::string word = argv[1];
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
  for (const auto& n : names)
    if (n == word) return false;
  const std::string near = granstiff::nearest_name(word, names);
  std::fprintf(stderr, "granstiff: error: no subcommand '%s'%s; the subcommands are:", word.c_str(),
               near.empty() ? "" : (" (did you mean '" + near + "'?)").c_str());
  for (const auto& n : names) std::fprintf(stderr, " %s", n.c_str());
  std::fprintf(stderr, " (granstiff --help)\n");
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "granstiff: measures the incremental stiffness tensor A_ijkl of stressed granular packings.\n"
      "simulate a scene (DEM) -> checkpoints; inspect a checkpoint; solve its contact network; probe it by DEM;\n"
      "plot a run's path; pipeline: all of it for every star point, with a report; import another program's packing; export one for ParaView.\n"
      "Exit status: 0 done, 1 failed (the reason on stderr), 2 a wrong command line."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(GRANSTIFF_VERSION_STRING));
  granstiff::register_simulate(app);
  granstiff::register_inspect(app);
  granstiff::register_solve(app);
  granstiff::register_plot(app);
  granstiff::register_probe(app);
  granstiff::register_pipeline(app);
  granstiff::register_import(app);
  granstiff::register_export(app);
  if (refuse_unknown_subcommand(app, argc, argv)) return kUsage;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // CLI11's own statuses (105, 106, 109, ...) are folded into one: the command line was wrong.
    const CLI::App* where = &app;
    while (!where->get_subcommands().empty()) where = where->get_subcommands().front();
    const std::string cmd = where == &app ? "granstiff" : "granstiff " + where->get_name();
    std::fprintf(stderr, "%s: error: %s (%s --help)\n", cmd.c_str(), e.what(), cmd.c_str());
    return kUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granstiff: error: %s\n", e.what());
    return kFailed;
  }
  return 0;
}
