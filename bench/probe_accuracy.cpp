// What a DEM probe set costs for the accuracy it gives (issue 5): on one checkpoint, mu raised to
// 1 (every contact sticks), probes at several strain sizes and relaxation tolerances, one-sided
// (loading) and central (the mean of loading and unloading), each against the direct static
// solve (frozen, prestress terms on) of the same state: wall time, ||A - A_ref|| / ||A_ref||, and
// the error in the major-symmetry defect. The reference's own time is the first row.
//   bench_probe_accuracy CHECKPOINT [--csv FILE] [--markdown FILE] [--sizes 1e-5,1e-6,1e-7]
//                        [--tolerances 1e-5,1e-6,1e-7,1e-8] [--threads N] [--replicate NX,NY,NZ] [--one-sided]
// --replicate probes NX x NY x NZ periodic copies of the cell (bench/replicate_state.hpp) against
// the cell's direct solve (the replica's A is the cell's); --one-sided skips the unloading half.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/replicate_state.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libdem/protocol/probe.hpp"
#include "libdem/protocol/stages.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Row {
  std::string method, setting;
  double seconds = 0, error = 0, symmetry_error = 0;
  std::int64_t steps = 0;
};

std::vector<double> numbers(const std::string& csv) {
  std::vector<double> v;
  std::stringstream s(csv);
  for (std::string x; std::getline(s, x, ',');) v.push_back(std::stod(x));
  return v;
}

std::int64_t steps_of(const dem::ProbeResult& r) {
  std::int64_t n = r.prerelaxation.steps + r.zero.steps;
  for (const auto& c : r.columns) n += c.run.steps;
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DEM probes (mu = 1): error against the direct static solve, and wall time"};
  std::string checkpoint, csv, markdown, sizes = "1e-5,1e-6,1e-7", tolerances = "1e-5,1e-6,1e-7,1e-8";
  int threads = 0;
  std::vector<int> copies = {1, 1, 1};
  bool one_sided = false;
  app.add_option("checkpoint", checkpoint)->required();
  app.add_option("--replicate", copies)->delimiter(',')->expected(3);
  app.add_flag("--one-sided", one_sided);
  app.add_option("--csv", csv);
  app.add_option("--markdown", markdown);
  app.add_option("--sizes", sizes);
  app.add_option("--tolerances", tolerances);
  app.add_option("--threads", threads);
  CLI11_PARSE(app, argc, argv);
  if (threads > 0) omp_set_num_threads(threads);

  dem::Checkpoint c = dem::read_checkpoint(checkpoint);
  const dem::Scene scene = dem::parse_scene(c.meta.scene_text, checkpoint);
  dem::Engine cell = dem::make_engine(scene, c.state);
  cell.set_friction(1.0);
  cell.initialise_forces();
  const bool replicated = copies[0] * copies[1] * copies[2] > 1;
  dem::Engine engine = replicated ? dem::make_engine(scene, bench::replicate_state(c.state, {copies[0], copies[1], copies[2]})) : cell;
  if (replicated) {
    engine.set_friction(1.0);
    engine.initialise_forces();
    std::fprintf(stderr, "replica: %zu particles, stress differs from the cell's by %.1e\n",
                 engine.state().particles.size(), (engine.stress() - cell.stress()).norm() / cell.stress().norm());
  }

  std::vector<Row> rows;
  auto t0 = Clock::now();
  stiff::SolveOptions frozen;
  frozen.contacts = stiff::ContactMode::frozen;
  const stiff::StaticSolveResult ref = stiff::static_solve(stiff::network_from_state(cell.state(), cell.law()), frozen);
  const double ref_seconds = since(t0);
  const double ref_norm = stiff::frobenius_norm(ref.A), ref_defect = stiff::major_symmetry_defect(ref.A);
  rows.push_back({"direct static solve (reference)", ref.solver.backend, ref_seconds, 0, 0, 0});
  std::fprintf(stderr, "reference: %s %.2f s, defect %.2e\n", ref.solver.backend.c_str(), ref_seconds, ref_defect);

  for (double h : numbers(sizes))
    for (double tol : numbers(tolerances)) {
      dem::ProbeSettings s;
      s.strain = h;
      s.tolerance = tol;
      s.max_steps = 400000;
      s.direction = dem::ProbeDirection::loading;
      t0 = Clock::now();
      const dem::ProbeResult lo = dem::run_probes(engine, s);
      const double t_lo = since(t0);
      char setting[64];
      std::snprintf(setting, sizeof setting, "h=%.0e tol=%.0e", h, tol);
      auto row = [&](const std::string& method, const stiff::Matrix6& A, double seconds, std::int64_t steps) {
        rows.push_back({method, setting, seconds, stiff::frobenius_norm(A - ref.A) / ref_norm,
                        std::abs(stiff::major_symmetry_defect(A) - ref_defect), steps});
        std::fprintf(stderr, "%s %s: %.2f s, error %.2e\n", method.c_str(), setting, seconds, rows.back().error);
      };
      row("DEM probes, one-sided", lo.A, t_lo, steps_of(lo));
      if (one_sided) continue;
      s.direction = dem::ProbeDirection::unloading;
      t0 = Clock::now();
      const dem::ProbeResult un = dem::run_probes(engine, s);
      const double t_un = since(t0);
      const stiff::Matrix6 central = 0.5 * (lo.A + un.A);
      row("DEM probes, central", central, t_lo + t_un, steps_of(lo) + steps_of(un));
    }

  std::ostringstream md;
  md << "checkpoint " << checkpoint << ": " << engine.state().particles.size() << " particles"
     << (replicated ? " (periodic replica; the reference is the cell's direct solve)" : "") << ", mu = 1 (frozen), " << omp_get_max_threads()
     << " threads\n\n| method | setting | wall s | steps | error ‖A − A_ref‖/‖A_ref‖ | error in symmetry defect |\n"
        "|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %s | %.2f | %lld | %.2e | %.2e |\n", r.method.c_str(), r.setting.c_str(),
                  r.seconds, static_cast<long long>(r.steps), r.error, r.symmetry_error);
    md << line;
  }
  std::fputs(md.str().c_str(), stdout);
  if (!markdown.empty()) std::ofstream(markdown) << md.str();
  if (!csv.empty()) {
    std::ofstream out(csv);
    out << "method,setting,seconds,steps,error,symmetry_error\n";
    for (const Row& r : rows)
      out << '"' << r.method << "\",\"" << r.setting << "\"," << r.seconds << ',' << r.steps << ',' << r.error << ','
          << r.symmetry_error << '\n';
  }
  return 0;
}
