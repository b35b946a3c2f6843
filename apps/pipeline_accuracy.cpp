// The report's "accuracy against time" table, measured at one star point in the pipeline run
// itself: every way granstiff has to get A there, as error against the direct solve x seconds.
// The reference is the frozen case already solved (mu = 1, prestress terms on: the tangent the
// DEM probes at mu = 1 measure, docs/probes.md), so the table costs only the other rows.
// bench/accuracy.sh runs the full grid (more tolerances, preconditioners, probe sizes).
#include <cstdio>
#include <stdexcept>

#include "apps/pipeline.hpp"
#include "libdem/protocol/probe.hpp"
#include "libdem/protocol/stages.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/stopwatch.hpp"
#include "libstiff/theory/estimate_set.hpp"

namespace granstiff::pipeline {

namespace {

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0e", v);
  return b;
}

// The probe sets: the cheapest, the most accurate one-sided, and central differences (which
// cancel the second-order term), chosen from bench_probe_accuracy's grid.
struct ProbeSet {
  double strain, tolerance;
  bool central;
};
constexpr ProbeSet probe_sets[] = {{1e-6, 1e-6, false}, {1e-7, 1e-8, false}, {1e-6, 1e-8, true}};

}  // namespace

std::vector<stiff::AccuracyRow> accuracy_study(const std::string& path, const stiff::StaticSolveResult& frozen,
                                               const AccuracySettings& settings) {
  if (frozen.options.contacts != stiff::ContactMode::frozen || !frozen.options.geometric)
    throw std::invalid_argument("accuracy_study: the reference must be the frozen solve with prestress terms on");
  std::vector<stiff::AccuracyRow> rows;
  const stiff::Matrix6& A_ref = frozen.A;
  const auto& t = frozen.timings;
  rows.push_back(stiff::accuracy_row("affine (Voigt)", "no solve", t.rattlers + t.assembly, frozen.A_affine, A_ref,
                                     "every particle follows the strain; rattlers + assembly"));
  rows.push_back(stiff::accuracy_row("direct", frozen.solver.backend, t.total, A_ref, A_ref,
                                     "the reference: the frozen case"));

  const stiff::CheckpointNetwork read = stiff::read_checkpoint_network(path);
  const dem::Checkpoint& cp = read.checkpoint;
  const stiff::ContactNetwork& net = read.network;
  // The theory's estimates of the same network and contact states (docs/theory.md); each one's
  // time includes the shared system build.
  using K = stiff::EstimateKind;
  for (const auto& e : stiff::theory_estimates(net, frozen.options, {K::pair, K::statistical, K::closed_form})) {
    const char* what = e.name == "pair"          ? "pair relaxation"
                       : e.name == "statistical" ? "statistical pair"
                                                 : "closed form";
    const char* setting = e.name == "pair"          ? "one 12x12 per contact"
                          : e.name == "statistical" ? "12 classes of cos(theta)"
                                                    : "measured fabric moments";
    char note[160];
    std::snprintf(note, sizeof note, "%zu pair problems (%zu by pseudo-inverse); defect floor %.1e", e.n_pairs,
                  e.n_pseudo_inverse, e.symmetry.floor);
    rows.push_back(stiff::accuracy_row(what, setting, e.seconds, e.A, A_ref,
                                       e.name == "closed_form" ? "isotropic, elastic: uniform springs" : note));
  }
  for (double tol : settings.iterative_tolerances) {
    stiff::SolveOptions o = frozen.options;
    o.backend = stiff::Backend::bicgstab;  // whatever K's symmetry, so the rows compare one method
    o.iterative.tolerance = tol;
    const stiff::StaticSolveResult r = stiff::static_solve(net, o);
    char note[160];
    std::snprintf(note, sizeof note, "%d iterations (max over columns), relative residual %.1e%s",
                  r.solver.iterations, r.solver.relative_residual, r.solver.converged ? "" : ", NOT CONVERGED");
    rows.push_back(stiff::accuracy_row(r.solver.backend, r.solver.preconditioner + ", tol " + sci(tol),
                                       r.timings.total, r.A, A_ref, note));
  }

  if (settings.probes) {
    dem::Engine engine = dem::engine_from_checkpoint(cp, path, 1.0);  // every contact sticks, as in the reference
    for (const ProbeSet& p : probe_sets) {
      dem::ProbeSettings s;
      s.strain = p.strain;
      s.tolerance = p.tolerance;
      const auto t0 = stiff::Clock::now();
      s.direction = dem::ProbeDirection::loading;
      dem::ProbeResult r = dem::run_probes(engine, s);
      stiff::Matrix6 A = r.A;
      bool converged = r.converged;
      if (p.central) {
        s.direction = dem::ProbeDirection::unloading;
        const dem::ProbeResult u = dem::run_probes(engine, s);
        A = 0.5 * (A + u.A);
        converged = converged && u.converged;
      }
      char setting[64];
      std::snprintf(setting, sizeof setting, "strain %.0e, relaxed to %.0e", p.strain, p.tolerance);
      rows.push_back(stiff::accuracy_row(p.central ? "DEM probes, central" : "DEM probes, one-sided", setting,
                                         stiff::seconds_since(t0), A, A_ref,
                                         std::string("mu = 1") + (converged ? "" : ", relaxation NOT CONVERGED")));
    }
  }
  return rows;
}

}  // namespace granstiff::pipeline
