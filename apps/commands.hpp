#pragma once
// Each subcommand of `granstiff` lives in its own file and registers itself here.
#include <CLI/CLI.hpp>

namespace granstiff {
void register_simulate(CLI::App& app);
void register_inspect(CLI::App& app);
void register_solve(CLI::App& app);  // apps/cmd_solve.cpp (libstiff)
void register_plot(CLI::App& app);   // apps/cmd_plot.cpp (runs apps/python/plot_run.py)
void register_probe(CLI::App& app);  // apps/cmd_probe.cpp (libdem probes, libstiff report)
void register_pipeline(CLI::App& app);  // apps/cmd_pipeline.cpp (simulate, analyse, report)
void register_import(CLI::App& app);    // apps/cmd_import.cpp (other programs' packings)
void register_export(CLI::App& app);    // apps/cmd_export.cpp (files for ParaView and others)
}  // namespace granstiff
