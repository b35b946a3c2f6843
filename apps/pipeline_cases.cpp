// The analyses `granstiff pipeline` runs at each star point: static solves of the checkpoint's
// contact network (frozen with and without the prestress terms, sliding loading with the contacts
// at the cap kept sliding and, optionally, with the active-set iteration, sliding unloading,
// sliding loading at other cap tolerances) and, optionally, the DEM probes (mu = 1 and the
// checkpoint's mu, loading).
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "apps/pipeline.hpp"
#include "libstiff/solve/stopwatch.hpp"
#include "libdem/protocol/probe.hpp"
#include "libdem/protocol/scene.hpp"
#include "libdem/protocol/stages.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/report.hpp"
#include "libstiff/solve/static_solve.hpp"

namespace granstiff::pipeline {

namespace {

using stiff::Clock;
using stiff::seconds_since;

std::string tolerance_name(double tol) {
  if (tol == 0) return "flags";
  std::ostringstream s;
  s << "tol" << tol;
  return s.str();
}

CaseSpec static_case(std::string name, std::string contacts, std::string direction, bool geometric, bool consistent,
                     double tol) {
  CaseSpec c;
  c.name = std::move(name);
  c.method = "static";
  c.contacts = std::move(contacts);
  c.direction = std::move(direction);
  c.geometric = geometric;
  c.consistent = consistent;
  c.cap_tolerance = tol;
  return c;
}

}  // namespace

dem::Engine probe_engine(const dem::Checkpoint& cp, const std::string& path, double mu) {
  const dem::Scene scene = dem::parse_scene(cp.meta.scene_text, path + ":/parameters/scene");
  dem::Engine engine = dem::make_engine(scene, cp.state);
  if (mu > 0 && mu != cp.state.friction) {
    engine.set_friction(mu);
    engine.initialise_forces();
  }
  return engine;
}

std::vector<CaseSpec> case_list(const CaseSettings& s) {
  std::vector<CaseSpec> cases;
  // mu = 1: every contact sticks. Prestress terms on is the tangent the DEM measures (the probes
  // compare with it, docs/probes.md); off is the classical symmetric-K estimate, for the defect.
  cases.push_back(static_case("frozen", "frozen", "loading", true, false, 0));
  cases.push_back(static_case("frozen_geometric_off", "frozen", "loading", false, false, 0));
  // Loading as the reference study defines it: every contact at the cap keeps sliding, in every
  // strain column (one factorisation). The active-set iteration makes each column the one-sided
  // tangent of its own increment; it costs 3-15 factorisations' worth at 10,000 spheres, so it is a
  // case of its own (cmd_pipeline.cpp decides when it runs).
  cases.push_back(static_case("sliding_loading", "sliding", "loading", true, false, s.cap_tolerance));
  if (s.consistent)
    cases.push_back(static_case("sliding_loading_consistent", "sliding", "loading", true, true, s.cap_tolerance));
  // Unloading: the contacts at the cap stick (one factorisation); its consistency counts say how
  // many of them would slide under the unloading increment (n_start_sliding in the report).
  cases.push_back(static_case("sliding_unloading", "sliding", "unloading", true, false, s.cap_tolerance));
  for (double tol : s.compare_tolerances)
    if (tol != s.cap_tolerance)
      cases.push_back(static_case("sliding_loading_" + tolerance_name(tol), "sliding", "loading", true, false, tol));
  for (CaseSpec& c : cases)
    if (c.contacts == "sliding") c.iterative_tolerance = s.sliding_iterative_tolerance;
  if (s.probes) {
    for (double mu : {1.0, 0.0}) {
      CaseSpec c;
      c.name = mu == 1.0 ? "probe_mu1_loading" : "probe_loading";
      c.method = "probe";
      c.contacts = mu == 1.0 ? "mu=1" : "mu=checkpoint";
      c.direction = "loading";
      c.mu = mu;
      c.strain = s.probe_strain;
      cases.push_back(c);
    }
  }
  return cases;
}

std::vector<CaseResult> run_cases(const std::string& path, std::uint64_t seed, const std::vector<CaseSpec>& cases,
                                  const CaseSettings& settings, double* read_seconds, stiff::StaticSolveResult* frozen) {
  const auto t_read = Clock::now();
  const dem::Checkpoint cp = dem::read_checkpoint(path);
  if (!cp.meta.star_point)
    throw std::runtime_error(path + ": /observables/star_point is missing (not a star-point checkpoint)");
  const dem::StarPoint& star = *cp.meta.star_point;
  const dem::HertzMindlin law = dem::HertzMindlin::of(cp.meta.material, cp.state.friction);
  stiff::ContactNetwork base;
  try {
    base = stiff::network_from_state(cp.state, law);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  if (base.n_contacts() == 0) throw std::runtime_error(path + ": the checkpoint holds no touching contact");
  if (read_seconds) *read_seconds = seconds_since(t_read);

  std::vector<CaseResult> rows;
  std::optional<stiff::StaticSolveResult> sticking;  // the frozen solve (prestress terms on), once done
  for (const CaseSpec& spec : cases) {
    CaseResult row;
    row.seed = seed;
    row.star_index = static_cast<int>(star.index);
    row.gamma_over_phi0 = star.gamma_over_phi0;
    row.gamma = star.gamma;
    row.pressure = star.pressure;
    row.q = star.q;
    row.spec = spec;
    const auto t0 = Clock::now();
    if (spec.method == "static") {
      stiff::ContactNetwork net = base;
      const stiff::CapCount cap = stiff::mark_sliding_at_cap(net, spec.contacts == "sliding" ? spec.cap_tolerance : 0.0);
      stiff::SolveOptions o;
      o.contacts = stiff::parse_contact_mode(spec.contacts);
      o.direction = stiff::parse_direction(spec.direction);
      o.geometric = spec.geometric;
      o.consistent = spec.consistent;
      if (spec.iterative_tolerance > 0) {
        o.backend = stiff::Backend::bicgstab;
        o.iterative.tolerance = spec.iterative_tolerance;
      }
      // The active set of each column is that of the increment's sense in the probes' convention:
      // loading +11 +22 -33 +23 +13 +12 (continuing the triaxial path), unloading the reverse.
      for (int m = 0; m < 6; ++m) o.column_sign[m] = dem::probe_sign(dem::parse_probe_direction(spec.direction), m);
      // Unloading sticks every contact: the frozen solve's K and A, with its own consistency counts.
      const bool reuse = sticking && o.contacts == stiff::ContactMode::sliding &&
                         o.direction == stiff::Direction::unloading && !o.consistent &&
                         o.geometric == sticking->options.geometric;
      stiff::StaticSolveResult r;
      try {
        r = reuse ? stiff::unloading_from_sticking(*sticking, net, o) : stiff::static_solve(net, o);
      } catch (const std::exception& e) {
        throw std::runtime_error(path + ": static solve " + spec.name + ": " + e.what());
      }
      if (o.contacts == stiff::ContactMode::frozen && o.geometric) sticking = r;
      row.seconds = seconds_since(t0);
      row.A = r.A;
      row.report = stiff::report_json(r, path, 0.0);
      if (reuse) row.report["solve_reused_from"] = "frozen";
      row.report["cap_tolerance"] = spec.cap_tolerance;
      row.report["column_sign"] = o.column_sign;
      row.n_particles = r.n_particles;
      row.n_contacts = r.n_contacts;
      row.n_active_contacts = r.n_active_contacts;
      row.n_rattlers = r.n_rattlers;
      row.n_flagged = cap.flagged;
      row.n_sliding = r.n_sliding;
      row.residual = r.residual;
      row.solves = reuse ? 0 : 1;
      double sum = 0;
      for (const auto& c : r.consistency) {
        row.converged = row.converged && c.converged;
        row.solves += c.iterations - 1;
        sum += c.n_sliding_assumed;
      }
      row.n_sliding_final = o.contacts == stiff::ContactMode::sliding ? sum / 6.0 : 0.0;
      row.t_assembly = r.timings.assembly;
      row.t_factorisation = r.timings.analyse + r.timings.factorise;
      row.t_solves = r.timings.solve;
    } else {
      dem::Engine engine = probe_engine(cp, path, spec.mu);
      dem::ProbeSettings s;
      s.direction = dem::parse_probe_direction(spec.direction);
      s.strain = spec.strain;
      s.tolerance = settings.probe_tolerance;
      const dem::ProbeResult r = dem::run_probes(engine, s);
      row.seconds = seconds_since(t0);
      row.A = r.A;
      row.report = stiff::tensor_report_json(r.A);
      row.report["method"] = "DEM probes";
      row.report["options"] = {{"mu", r.friction}, {"direction", spec.direction}, {"strain", s.strain},
                               {"tolerance", s.tolerance}, {"prerelax_factor", s.prerelax_factor}};
      row.report["seconds"] = r.seconds;
      row.n_particles = static_cast<std::size_t>(r.n_particles);
      row.n_contacts = static_cast<std::size_t>(r.n_contacts);
      row.n_active_contacts = row.n_contacts;
      row.n_flagged = 0;
      for (auto f : base.sliding) row.n_flagged += f != 0;
      row.n_sliding = static_cast<std::size_t>(r.n_sliding);
      row.converged = r.converged;
      row.solves = 0;
    }
    row.tensor = stiff::tensor_report_json(row.A);
    rows.push_back(std::move(row));
  }
  if (frozen && sticking) *frozen = std::move(*sticking);
  return rows;
}

}  // namespace granstiff::pipeline
