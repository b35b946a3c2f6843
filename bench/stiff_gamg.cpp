// The gamg backend (PETSc's algebraic multigrid with the rigid-body near-null space, CG or GMRES)
// against the direct solve of the same checkpoint, for the frozen case with and without the
// prestress terms and the sliding loading case: seconds (set-up of the hierarchy, solves), the
// largest iteration count of the six columns, and the error of A, at relative residuals 1e-3 .. 1e-8.
// Usage: bench_stiff_gamg CHECKPOINT [--repeats R]   (medians of R runs; default 3)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_stiff_gamg CHECKPOINT [--repeats R]\n");
    return 2;
  }
  int repeats = 3;
  for (int i = 2; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--repeats")) repeats = std::max(1, std::atoi(argv[++i]));
  if (!stiff::gamg_available()) {
    std::fprintf(stderr, "bench_stiff_gamg: this build has no PETSc (install petsc-dev: scripts/setup)\n");
    return 1;
  }
  const auto read = stiff::read_checkpoint_network(argv[1]);
  std::printf("%s: %zu particles, %zu contacts; medians of %d runs\n\n", argv[1], read.network.n_particles(),
              read.network.n_contacts(), repeats);
  struct Case {
    const char* name;
    stiff::ContactMode contacts;
    bool geometric;
  };
  for (const Case& c : {Case{"frozen, prestress off (symmetric: CG)", stiff::ContactMode::frozen, false},
                        Case{"frozen, prestress on (GMRES)", stiff::ContactMode::frozen, true},
                        Case{"sliding loading, prestress on (GMRES)", stiff::ContactMode::sliding, true}}) {
    stiff::SolveOptions o;
    o.contacts = c.contacts;
    o.geometric = c.geometric;
    std::vector<double> direct_s;
    stiff::StaticSolveResult direct;
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = Clock::now();
      direct = stiff::static_solve(read.network, o);
      direct_s.push_back(since(t0));
    }
    std::printf("### %s\n\ndirect (%s): %.2f s\n\n", c.name, direct.solver.backend.c_str(), median(direct_s));
    std::printf("| tolerance | total s | set-up s | solves s | iterations | error of A | direct / gamg |\n"
                "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for (double tol : {1e-3, 1e-4, 1e-5, 1e-6, 1e-8}) {
      o.backend = stiff::Backend::gamg;
      o.iterative.tolerance = tol;
      std::vector<double> total, setup, solves;
      stiff::StaticSolveResult r;
      for (int k = 0; k < repeats; ++k) {
        const auto t0 = Clock::now();
        r = stiff::static_solve(read.network, o);
        total.push_back(since(t0));
        setup.push_back(r.timings.factorise);
        solves.push_back(r.timings.solve);
      }
      std::printf("| %.0e | %.2f | %.2f | %.2f | %d | %.1e | %.2f |\n", tol, median(total), median(setup),
                  median(solves), r.solver.iterations, (r.A - direct.A).norm() / direct.A.norm(),
                  median(direct_s) / median(total));
    }
    o.backend = stiff::Backend::automatic;
    std::printf("\n");
  }
  return 0;
}
