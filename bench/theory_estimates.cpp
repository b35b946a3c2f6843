// The pair theories against the direct static solve on one checkpoint: the time of the network
// pair relaxation and of the statistical estimate (median of R runs) beside the direct solve's,
// measured in the same run, each estimate's error ||A - A_full|| / ||A_full||, its symmetry
// diagnostics, and the speed-up of pair + statistical over the solve. Usage:
//   bench_theory_estimates CHECKPOINT [--contacts frozen|sliding] [--direction loading|unloading]
//                          [--geometric on|off] [--repeats R] [--cap-tolerance T] [--no-solve]
// The estimates share one system build (as a caller asking for several does); each row's time is
// the build plus the estimate. Wall clock and process CPU time are both printed: on a shared
// machine the wall clock also counts other processes' turns.
// Defaults: sliding loading with prestress terms (the pipeline's question), R = 5, the
// checkpoint's own sliding flags (T = 0; T > 0 marks every contact within T of the cap as well).
// --no-solve times the estimates only (errors against the solve are then not printed): for profiling.
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <string>
#include <vector>

#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/solve/stopwatch.hpp"
#include "libstiff/theory/mean_field.hpp"
#include "libstiff/theory/moment_closure.hpp"
#include "libstiff/theory/pair_relaxation.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

// CPU seconds of the whole process (all threads): the machine may be shared, and wall time then
// counts the other processes' turns too.
double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double rel(const stiff::Matrix6& a, const stiff::Matrix6& b) { return (a - b).norm() / b.norm(); }

void row(const char* name, double seconds, const stiff::Matrix6& A, const stiff::Matrix6& A_full,
         const stiff::TheoryEstimate* est) {
  const auto ti = stiff::closest_transversely_isotropic(A, false);
  std::printf("%-13s %9.4f  %9.2e  %7.4f %7.4f %7.4f %7.4f  %+8.2f%%  %8.2e", name, seconds,
              &A == &A_full ? 0.0 : rel(A, A_full), ti.A1111 * 1e-9, ti.A3333 * 1e-9, ti.A1133 * 1e-9,
              ti.A3311 * 1e-9, 100 * (ti.A1133 - ti.A3311) / ti.A3333, stiff::major_symmetry_defect(A));
  if (est)
    std::printf("  %8.2e %8.2e %8.2e  %6.3f", est->symmetry.affine_defect, est->symmetry.fluctuation_defect,
                est->symmetry.floor, est->admissibility.inadmissible_fraction);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string checkpoint;
  stiff::SolveOptions opt;
  opt.contacts = stiff::ContactMode::sliding;
  int repeats = 5;
  double cap_tolerance = 0;
  bool solve = true;
  try {
    for (int k = 1; k < argc; ++k) {
      const std::string a = argv[k];
      auto next = [&]() {
        if (k + 1 >= argc) throw std::invalid_argument(a + ": needs a value");
        return std::string(argv[++k]);
      };
      if (a == "--contacts") opt.contacts = stiff::parse_contact_mode(next());
      else if (a == "--direction") opt.direction = stiff::parse_direction(next());
      else if (a == "--geometric") {
        const std::string v = next();
        if (v != "on" && v != "off") throw std::invalid_argument("--geometric: on or off, not '" + v + "'");
        opt.geometric = v == "on";
      } else if (a == "--repeats") repeats = std::max(1, std::stoi(next()));
      else if (a == "--cap-tolerance") cap_tolerance = std::stod(next());
      else if (a == "--no-solve") solve = false;
      else if (!a.empty() && a[0] != '-' && checkpoint.empty()) checkpoint = a;
      else throw std::invalid_argument("unknown argument '" + a + "'");
    }
    if (checkpoint.empty()) throw std::invalid_argument("usage: bench_theory_estimates CHECKPOINT [options]");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_theory_estimates: %s\n", e.what());
    return 2;
  }

  stiff::ContactNetwork net = stiff::read_network(checkpoint);
  const stiff::CapCount cap = stiff::mark_sliding_at_cap(net, cap_tolerance);
  std::printf("%s: %zu particles, %zu contacts, mu %.2f, %zu at the cap; %s %s, prestress terms %s\n",
              checkpoint.c_str(), net.n_particles(), net.n_contacts(), net.friction, cap.marked,
              stiff::to_string(opt.contacts).c_str(), stiff::to_string(opt.direction).c_str(),
              opt.geometric ? "on" : "off");

  const double cpu_full0 = process_cpu_seconds();
  stiff::StaticSolveResult full;
  if (solve) {
    full = stiff::static_solve(net, opt);
    std::printf("direct solve: %s, %.3f s (%.3f s CPU), %zu sliding\n", full.solver.backend.c_str(),
                full.timings.total, process_cpu_seconds() - cpu_full0, full.n_sliding);
  }
  const double cpu_full = process_cpu_seconds() - cpu_full0;

  // One system per run (backbone, contact states, elements, per-particle sums), shared by the
  // estimates as a caller asking for several pays it; each row's time is the build plus its own.
  std::vector<double> t_build, t_pair, t_stat, t_iso, t_cf, cpu_all;
  stiff::TheoryEstimate pair, stat, stat_iso;
  stiff::ClosedFormEstimate cf;
  stiff::StatisticalOptions iso;
  iso.isotropic = true;
  std::vector<double> cpu_build, cpu_pair, cpu_stat;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = process_cpu_seconds();
    auto t0 = stiff::Clock::now();
    const stiff::PairSystem S = stiff::build_pair_system(net, opt);
    t_build.push_back(stiff::seconds_since(t0));
    const double c1 = process_cpu_seconds();
    t0 = stiff::Clock::now();
    pair = stiff::pair_relaxation(S, opt);
    t_pair.push_back(stiff::seconds_since(t0));
    const double c2 = process_cpu_seconds();
    t0 = stiff::Clock::now();
    stat = stiff::statistical_estimate(S, opt);
    t_stat.push_back(stiff::seconds_since(t0));
    const double c3 = process_cpu_seconds();
    cpu_all.push_back(c3 - c0);
    cpu_build.push_back(c1 - c0), cpu_pair.push_back(c2 - c1), cpu_stat.push_back(c3 - c2);
    t0 = stiff::Clock::now();
    stat_iso = stiff::statistical_estimate(S, opt, iso);
    t_iso.push_back(stiff::seconds_since(t0));
    t0 = stiff::Clock::now();
    cf = stiff::closed_form_estimate(S);
    t_cf.push_back(stiff::seconds_since(t0));
  }
  if (!solve) {
    std::printf("system build %.4f s, pair %.4f s, statistical %.4f s, isotropic %.4f s, closed form %.4f s "
                "(medians of %d)\n", median(t_build), median(t_pair), median(t_stat), median(t_iso), median(t_cf), repeats);
    std::printf("CPU: system build %.4f s, pair %.4f s, statistical %.4f s\n", median(cpu_build), median(cpu_pair),
                median(cpu_stat));
    std::printf("pair + statistical: %.4f s wall, %.4f s CPU (medians of %d)\n",
                median(t_build) + median(t_pair) + median(t_stat), median(cpu_all), repeats);
    return 0;
  }
  // The floors (every contact sticking), outside the timings.
  stiff::SolveOptions sticking = opt;
  sticking.contacts = stiff::ContactMode::frozen;
  const stiff::PairSystem S0 = stiff::build_pair_system(net, sticking);
  pair.symmetry.floor = stiff::pair_relaxation(S0, sticking).symmetry.defect;
  stat.symmetry.floor = stiff::statistical_estimate(S0, sticking).symmetry.defect;
  stat_iso.symmetry.floor = stiff::statistical_estimate(S0, sticking, iso).symmetry.defect;
  const stiff::PairSystem S = stiff::build_pair_system(net, opt);
  const stiff::TheoryEstimate affine = stiff::affine_estimate(S, opt);

  std::printf("\n%-13s %9s  %9s  %7s %7s %7s %7s  %9s  %8s  %8s %8s %8s  %6s\n", "estimate", "seconds", "error",
              "A1111", "A3333", "A1133", "A3311", "13-31/33", "defect", "affine", "fluct", "floor", "inadm");
  std::printf("%-13s %9s  %9s  %7s %7s %7s %7s\n", "", "", "", "GPa", "GPa", "GPa", "GPa");
  row("affine", full.timings.rattlers + full.timings.assembly, full.A_affine, full.A, &affine);
  const double build = median(t_build);
  row("pair", build + median(t_pair), pair.A, full.A, &pair);
  row("statistical", build + median(t_stat), stat.A, full.A, &stat);
  row("stat. iso", build + median(t_iso), stat_iso.A, full.A, &stat_iso);
  row("closed form", build + median(t_cf), cf.estimate.A, full.A, nullptr);
  row("full", full.timings.total, full.A, full.A, nullptr);
  const double both = build + median(t_pair) + median(t_stat), both_cpu = median(cpu_all);
  std::printf("\nsystem build %.4f s, pair %.4f s, statistical %.4f s (medians of %d)\n", build, median(t_pair),
              median(t_stat), repeats);
  std::printf("CPU: system build %.4f s, pair %.4f s, statistical %.4f s\n", median(cpu_build), median(cpu_pair),
              median(cpu_stat));
  std::printf("pair + statistical: %.4f s; direct solve %.3f s: %.1fx faster (wall clock)\n", both,
              full.timings.total, full.timings.total / both);
  std::printf("pair + statistical: %.4f s CPU; direct solve %.3f s CPU: %.1fx less CPU time\n", both_cpu, cpu_full,
              cpu_full / both_cpu);
  const auto& m = cf.fabric.moments;
  std::printf("measured fabric: z %.3f m0 %.3f a1 %.3f b0 %.3f b1 %.3f c0 %.3f c1 %.3f; closed form g_n %.4f "
              "g_v %.4f f_t %.4f\n",
              cf.fabric.coordination, m.m0, m.a1, m.b0, m.b1, m.c0, m.c1, cf.closed.g_n, cf.closed.g_v, cf.closed.f_t);
  std::printf("pair problems %zu (pseudo-inverse %zu); full solve inadmissible sliding per column:", pair.n_pairs,
              pair.n_pseudo_inverse);
  for (int c = 0; c < 6; ++c) std::printf(" %d", full.consistency[c].n_stop_sliding);
  std::printf(" of %zu\n", full.n_sliding);
  return 0;
}
