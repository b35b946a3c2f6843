// The consistent sliding solve (issue 6): each strain column's active-set iteration re-solved by
// GMRES on the previous LU factors, against the reference that factorises anew for every
// re-solve, on the same checkpoint in the same run. Usage:
//   bench_active_set CHECKPOINT [CHECKPOINT ...] [--cap-tolerance T] [--repeats R] [--markdown FILE]
// For each checkpoint: wall time of both (median of R), factorisations, GMRES iterations, the
// contacts kept sliding per column, and ||A_reuse - A_refactorise|| / ||A_refactorise||.
// Contacts at the cap: those within T (relative) of mu f_N, as the pipeline marks them (1e-3).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

struct Run {
  double seconds = 0;
  stiff::StaticSolveResult result;
};

Run run(const stiff::ContactNetwork& net, bool reuse) {
  stiff::SolveOptions o;
  o.contacts = stiff::ContactMode::sliding;
  o.direction = stiff::Direction::loading;
  o.consistent = true;
  o.resolve_on_factors = reuse;
  o.column_sign = {1, 1, -1, 1, 1, 1};  // the probes' loading senses (docs/probes.md)
  const auto t0 = Clock::now();
  Run r;
  r.result = stiff::static_solve(net, o);
  r.seconds = since(t0);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Consistent sliding solve: GMRES re-solves on the previous factors vs a factorisation per re-solve"};
  std::vector<std::string> paths;
  double cap_tolerance = 1e-3;
  int repeats = 1;
  bool reference = true;
  std::string markdown;
  app.add_option("checkpoints", paths, "Star-point checkpoints (.h5)")->required()->check(CLI::ExistingFile);
  app.add_option("--cap-tolerance", cap_tolerance, "Contacts within this of mu f_N count as at the cap")
      ->check(CLI::Range(0.0, 0.5));
  app.add_option("--repeats", repeats, "Runs of each method (median)")->check(CLI::PositiveNumber);
  app.add_option("--markdown", markdown, "Also write the table to this file");
  app.add_flag("!--no-reference", reference, "Skip the factorisation-per-re-solve reference (slow at 10k)");
  CLI11_PARSE(app, argc, argv);

  std::ostringstream table;
  table << "| checkpoint | N | at cap | refactorise s | reuse s | speed-up | factorisations (ref / reuse) | GMRES its | "
           "sliding kept per column | max settle its | rel. diff A |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& path : paths) {
    stiff::ContactNetwork net = stiff::read_network(path);
    const stiff::CapCount cap = stiff::mark_sliding_at_cap(net, cap_tolerance);
    std::vector<double> t_ref, t_reuse;
    Run ref, reuse;
    for (int k = 0; k < repeats; ++k) {  // alternated, so that a burst of load hits both alike
      if (reference) {
        ref = run(net, false);
        t_ref.push_back(ref.seconds);
      }
      reuse = run(net, true);
      t_reuse.push_back(reuse.seconds);
    }
    int f_ref = reference ? 1 : 0, f_reuse = 1, gmres = 0, settle = 0;
    std::string kept;
    for (int m = 0; m < 6; ++m) {
      const auto& a = ref.result.consistency[m];
      const auto& b = reuse.result.consistency[m];
      if (reference) f_ref += a.iterations - 1;
      f_reuse += b.factorisations;
      gmres += b.gmres_iterations;
      settle = std::max(settle, b.iterations);
      kept += (m ? "/" : "") + std::to_string(b.n_sliding_assumed);
      if (reference && a.n_sliding_assumed != b.n_sliding_assumed)
        kept += "(ref " + std::to_string(a.n_sliding_assumed) + ")";
    }
    const double diff = reference ? (reuse.result.A - ref.result.A).norm() / ref.result.A.norm() : NAN;
    char line[512];
    std::snprintf(line, sizeof line, "| %s | %zu | %zu | %.2f | %.2f | %.1fx | %d / %d | %d | %s | %d | %.1e |\n",
                  path.c_str(), net.n_particles(), cap.marked, median(t_ref), median(t_reuse),
                  median(t_ref) / median(t_reuse), f_ref, f_reuse, gmres, kept.c_str(), settle, diff);
    table << line;
    std::fputs(line, stdout);
    for (const Run* r : {&ref, &reuse}) {
      if (r == &ref && !reference) continue;
      const stiff::Timings& t = r->result.timings;
      std::printf("    %s: assembly %.2f  floppy %.2f  analyse %.2f  factorise %.2f  solve %.2f  checks %.2f  total %.2f s\n",
                  r == &ref ? "refactorise" : "reuse      ", t.assembly, t.floppy, t.analyse, t.factorise, t.solve,
                  t.checks, t.total);
      std::printf("    %s per column (solves / own factorisations / GMRES iterations):", r == &ref ? "refactorise" : "reuse      ");
      for (const auto& c : r->result.consistency) std::printf(" %d/%d/%d", c.iterations, c.factorisations, c.gmres_iterations);
      std::printf("\n");
    }
    std::fflush(stdout);
  }
  std::printf("\n%s", table.str().c_str());
  if (!markdown.empty()) std::ofstream(markdown) << table.str();
  return 0;
}
