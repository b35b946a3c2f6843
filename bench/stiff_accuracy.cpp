// What accuracy costs in time (issue 5, libstiff side): on one checkpoint, a table of
// method x setting -> wall time, ||A - A_ref|| / ||A_ref|| and the error of the major-symmetry
// defect, with A_ref the direct solve. Usage:
//   bench_stiff_accuracy CHECKPOINT [--geometric on|off] [--repeats R] [--tolerances 1e-2,1e-4,...]
//                        [--preconditioners block-jacobi,jacobi,ichol] [--csv FILE]
//                        [--replicate NX,NY,NZ [--predicted-direct SECONDS]] [--sliding CAP_TOLERANCE]
// Series: the affine (Voigt) estimate (time: rattlers + assembly, all it needs); the direct solve
// (CHOLMOD with --geometric off, UMFPACK with it on); the iterative solve (CG off, BiCGSTAB on) at
// each tolerance with each preconditioner. Times are static_solve's own totals (reading the
// checkpoint excluded), median of R runs. DEM probes append rows of the same type
// (libstiff/solve/accuracy.hpp). --replicate solves the iterative series on NX x NY x NZ periodic copies
// of the cell (bench/replicate_state.hpp: the same A) against the cell's direct solve, and
// --predicted-direct adds the replica's direct solve as a predicted row (bench_stiff_scaling's fit).
// --sliding T: sliding loading instead of frozen, every contact within T of mu f_N at the cap kept
// sliding in every column (not iterated: one fixed K, so that direct and iterative solves answer
// the same question); use with --geometric on (the pipeline's prestress setting).
#include <algorithm>
#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "bench/replicate_state.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libstiff/solve/accuracy.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0e", v);
  return b;
}

// R runs of one configuration: the last result and the median total time.
stiff::StaticSolveResult timed(const stiff::ContactNetwork& net, const stiff::SolveOptions& o, int repeats,
                               double& seconds, double* affine_seconds = nullptr) {
  std::vector<double> t, ta;
  stiff::StaticSolveResult r;
  for (int k = 0; k < repeats; ++k) {
    r = stiff::static_solve(net, o);
    t.push_back(r.timings.total);
    ta.push_back(r.timings.rattlers + r.timings.assembly);
  }
  seconds = median(t);
  if (affine_seconds) *affine_seconds = median(ta);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::string checkpoint, csv, geometric = "off";
  int repeats = 3;
  std::vector<double> tolerances = {1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
  std::vector<std::string> preconditioners;
  std::array<int, 3> copies = {1, 1, 1};
  double predicted_direct = 0, sliding_tolerance = -1;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() { return k + 1 < argc ? std::string(argv[++k]) : std::string(); };
    if (a == "--csv") csv = next();
    else if (a == "--geometric") geometric = next();
    else if (a == "--repeats") repeats = std::max(1, std::stoi(next()));
    else if (a == "--predicted-direct") predicted_direct = std::stod(next());
    else if (a == "--sliding") sliding_tolerance = std::stod(next());
    else if (a == "--replicate") {
      const auto n = split(next());
      if (n.size() != 3) {
        std::fprintf(stderr, "bench_stiff_accuracy: --replicate wants NX,NY,NZ\n");
        return 1;
      }
      for (int d = 0; d < 3; ++d) copies[d] = std::stoi(n[d]);
    }
    else if (a == "--tolerances") {
      tolerances.clear();
      for (const auto& t : split(next())) tolerances.push_back(std::stod(t));
    } else if (a == "--preconditioners") preconditioners = split(next());
    else if (a == "-h" || a == "--help" || a.rfind("--", 0) == 0) {
      std::printf("usage: %s CHECKPOINT [--geometric on|off] [--repeats R] [--tolerances T1,T2,...] "
                  "[--preconditioners block-jacobi,jacobi,ichol,ilut] [--csv FILE] [--sliding CAP_TOLERANCE]\n", argv[0]);
      return a == "-h" || a == "--help" ? 0 : 1;
    } else checkpoint = a;
  }
  if (checkpoint.empty()) {
    std::fprintf(stderr, "bench_stiff_accuracy: a checkpoint is required (--help)\n");
    return 1;
  }
  const bool geom = geometric == "on";
  if (preconditioners.empty())
    preconditioners = geom ? std::vector<std::string>{"block-jacobi", "jacobi"}
                           : std::vector<std::string>{"block-jacobi", "jacobi", "ichol"};
  stiff::ContactNetwork cell = stiff::read_network(checkpoint);
  std::size_t n_sliding = 0;
  if (sliding_tolerance >= 0) n_sliding = stiff::mark_sliding_at_cap(cell, sliding_tolerance).marked;
  const bool replicated = copies[0] * copies[1] * copies[2] > 1;
  stiff::ContactNetwork replica;
  if (replicated) {
    const dem::Checkpoint cp = dem::read_checkpoint(checkpoint);
    replica = stiff::network_from_state(bench::replicate_state(cp.state, copies),
                                        dem::HertzMindlin::of(cp.meta.material, cp.state.friction));
  }
  const stiff::ContactNetwork& net = replicated ? replica : cell;

  stiff::SolveOptions o;
  o.geometric = geom;
  if (sliding_tolerance >= 0) {
    if (replicated) {
      std::fprintf(stderr, "bench_stiff_accuracy: --sliding with --replicate is not supported\n");
      return 1;
    }
    o.contacts = stiff::ContactMode::sliding;
    o.direction = stiff::Direction::loading;
  }
  double direct_seconds = 0, affine_seconds = 0;
  const stiff::StaticSolveResult ref = timed(cell, o, repeats, direct_seconds, &affine_seconds);
  const std::string mode = sliding_tolerance >= 0 ? "sliding loading (" + std::to_string(n_sliding) +
                                                        " contacts at the cap kept sliding, not iterated)"
                                                  : std::string("frozen");
  std::printf("## accuracy against time: %s%s\n\n%zu particles, %zu contacts, %zu unknowns; %s, --geometric %s; "
              "reference: %s (%s), residual %.1e; times: median of %d runs of static_solve (read excluded)\n\n",
              checkpoint.c_str(), replicated ? (" replicated " + std::to_string(copies[0]) + "x" + std::to_string(copies[1]) + "x" + std::to_string(copies[2])).c_str() : "",
              ref.n_particles, ref.n_contacts, ref.n_unknowns, mode.c_str(), geometric.c_str(),
              ref.solver.backend.c_str(), ref.solver.method.c_str(), ref.residual, repeats);
  if (replicated)
    std::printf("The direct solve (reference) is the cell's (%zu particles); the iterative rows solve the replica, "
                "%zu particles, %zu contacts (its A is the cell's).\n\n", ref.n_particles, net.n_particles(),
                net.n_contacts());
  std::vector<stiff::AccuracyRow> rows;
  rows.push_back(stiff::accuracy_row("affine (Voigt)", "no solve", affine_seconds, ref.A_affine, ref.A,
                                     "rattlers + assembly"));
  rows.push_back(stiff::accuracy_row("direct", ref.solver.backend, direct_seconds, ref.A, ref.A,
                                     std::string(replicated ? "the cell's; " : "") + "reference; factorisation " +
                                         std::to_string(ref.timings.factorise).substr(0, 5) + " s"));
  if (replicated && predicted_direct > 0)
    rows.push_back(stiff::accuracy_row("direct (replica, PREDICTED)", ref.solver.backend, predicted_direct, ref.A, ref.A,
                                       "predicted by bench_stiff_scaling's fit, not run"));
  std::fflush(stdout);
  for (const auto& p : preconditioners) {
    for (double tol : tolerances) {
      stiff::SolveOptions it = o;
      it.backend = stiff::Backend::iterative;
      it.iterative.tolerance = tol;
      it.iterative.preconditioner = stiff::parse_preconditioner(p);
      double seconds = 0;
      stiff::StaticSolveResult r;
      try {
        r = timed(net, it, repeats, seconds);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s, tol %g: %s\n", p.c_str(), tol, e.what());
        continue;
      }
      char note[320];
      const auto& t = r.timings;
      std::snprintf(note, sizeof note,
                    "%d iterations (max over columns), residual %.1e%s%s; s: rattlers %.2f, assembly %.2f, floppy %.2f, "
                    "setup %.2f, solve %.2f, checks %.2f",
                    r.solver.iterations, r.solver.relative_residual, r.solver.converged ? "" : ", NOT CONVERGED",
                    r.defined ? "" : ", defined = false", t.rattlers, t.assembly, t.floppy, t.analyse + t.factorise,
                    t.solve, t.checks);
      rows.push_back(stiff::accuracy_row(r.solver.backend, p + ", tol " + sci(tol), seconds, r.A, ref.A, note));
      std::fprintf(stderr, "  %s %s tol %g: %.2f s, error %.2e\n", r.solver.backend.c_str(), p.c_str(), tol, seconds,
                   rows.back().error);
    }
  }
  std::printf("%s", stiff::accuracy_markdown(rows).c_str());
  if (!csv.empty()) {
    stiff::write_accuracy_csv(csv, rows);
    std::printf("\nCSV: %s\n", csv.c_str());
  }
  return 0;
}
