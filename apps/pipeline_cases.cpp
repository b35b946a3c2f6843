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

CaseSpec static_case(CaseKind kind, stiff::ContactMode contacts, stiff::Direction direction, bool geometric,
                     bool consistent, double tol) {
  CaseSpec c;
  c.kind = kind;
  c.name = case_name(kind, tol);
  c.method = CaseMethod::static_solve;
  c.contacts = contacts;
  c.direction = direction;
  c.geometric = geometric;
  c.consistent = consistent;
  c.cap_tolerance = tol;
  return c;
}

dem::ProbeDirection probe_direction(stiff::Direction d) {
  return d == stiff::Direction::loading ? dem::ProbeDirection::loading : dem::ProbeDirection::unloading;
}

}  // namespace

std::string case_name(CaseKind kind, double cap_tolerance) {
  switch (kind) {
    case CaseKind::frozen: return "frozen";
    case CaseKind::frozen_geometric_off: return "frozen_geometric_off";
    case CaseKind::sliding_loading: return "sliding_loading";
    case CaseKind::sliding_loading_consistent: return "sliding_loading_consistent";
    case CaseKind::sliding_unloading: return "sliding_unloading";
    case CaseKind::sliding_loading_tolerance: return "sliding_loading_" + tolerance_name(cap_tolerance);
    case CaseKind::probe_mu1_loading: return "probe_mu1_loading";
    case CaseKind::probe_loading: return "probe_loading";
  }
  throw std::logic_error("case_name: unknown case kind");
}

std::string method_text(const CaseSpec& c) { return c.method == CaseMethod::static_solve ? "static" : "probe"; }

std::string contacts_text(const CaseSpec& c) {
  if (c.method == CaseMethod::probes) return c.mu == 1.0 ? "mu=1" : "mu=checkpoint";
  return stiff::to_string(c.contacts);
}

std::string case_description(const CaseSpec& c) {
  switch (c.kind) {
    case CaseKind::frozen: return "frozen (mu = 1, every contact sticks; prestress terms on)";
    case CaseKind::frozen_geometric_off: return "frozen, prestress terms off";
    case CaseKind::sliding_loading:
      return "mu of the scene, loading: every contact at the cap keeps sliding, in every strain column (the "
             "reference study's loading tangent; one factorisation)";
    case CaseKind::sliding_loading_consistent:
      return "mu of the scene, loading, active set iterated per strain column (`--consistent`): each column is the "
             "one-sided tangent of its own increment";
    case CaseKind::sliding_unloading:
      return "mu of the scene, unloading (contacts at the cap stick; no active-set iteration)";
    case CaseKind::sliding_loading_tolerance: {
      std::ostringstream s;
      s << "sliding loading, cap tolerance " << c.cap_tolerance << (c.cap_tolerance == 0 ? " (flags only)" : "");
      return s.str();
    }
    case CaseKind::probe_mu1_loading: return "DEM probes, mu = 1, loading";
    case CaseKind::probe_loading: return "DEM probes, mu of the scene, loading";
  }
  throw std::logic_error("case_description: unknown case kind");
}

bool estimates_case(const CaseSpec& c) {
  return c.method == CaseMethod::static_solve && !c.consistent && main_case(c);
}

bool main_case(const CaseSpec& c) { return c.kind != CaseKind::sliding_loading_tolerance; }

bool tolerance_study_case(const CaseSpec& c) {
  return c.kind == CaseKind::sliding_loading || c.kind == CaseKind::sliding_loading_tolerance;
}

nlohmann::json case_json(const CaseSpec& c) {
  return {{"name", c.name},
          {"method", method_text(c)},
          {"contacts", contacts_text(c)},
          {"direction", stiff::to_string(c.direction)},
          {"geometric", c.geometric},
          {"consistent", c.consistent},
          {"cap_tolerance", c.cap_tolerance},
          {"mu", c.mu},
          {"description", case_description(c)},
          {"main", main_case(c)},
          {"estimates", estimates_case(c)},
          {"tolerance_study", tolerance_study_case(c)}};
}

std::vector<CaseSpec> case_list(const CaseSettings& s) {
  using stiff::ContactMode;
  using stiff::Direction;
  std::vector<CaseSpec> cases;
  // mu = 1: every contact sticks. Prestress terms on is the tangent the DEM measures (the probes
  // compare with it, docs/probes.md); off is the classical symmetric-K estimate, for the defect.
  cases.push_back(static_case(CaseKind::frozen, ContactMode::frozen, Direction::loading, true, false, 0));
  cases.push_back(static_case(CaseKind::frozen_geometric_off, ContactMode::frozen, Direction::loading, false, false, 0));
  // Loading as the reference study defines it: every contact at the cap keeps sliding, in every
  // strain column (one factorisation). The active-set iteration makes each column the one-sided
  // tangent of its own increment; it costs several factorisations' worth, so it is a case of its
  // own (cmd_pipeline.cpp decides when it runs).
  cases.push_back(
      static_case(CaseKind::sliding_loading, ContactMode::sliding, Direction::loading, true, false, s.cap_tolerance));
  if (s.consistent)
    cases.push_back(static_case(CaseKind::sliding_loading_consistent, ContactMode::sliding, Direction::loading, true,
                                true, s.cap_tolerance));
  // Unloading: the contacts at the cap stick (one factorisation); its consistency counts say how
  // many of them would slide under the unloading increment (n_start_sliding in the report).
  cases.push_back(
      static_case(CaseKind::sliding_unloading, ContactMode::sliding, Direction::unloading, true, false, s.cap_tolerance));
  for (double tol : s.compare_tolerances)
    if (tol != s.cap_tolerance)
      cases.push_back(
          static_case(CaseKind::sliding_loading_tolerance, ContactMode::sliding, Direction::loading, true, false, tol));
  for (CaseSpec& c : cases)
    if (c.contacts == ContactMode::sliding) c.iterative_tolerance = s.sliding_iterative_tolerance;
  if (s.probes) {
    for (CaseKind kind : {CaseKind::probe_mu1_loading, CaseKind::probe_loading}) {
      CaseSpec c;
      c.kind = kind;
      c.name = case_name(kind, 0);
      c.method = CaseMethod::probes;
      c.direction = Direction::loading;
      c.mu = kind == CaseKind::probe_mu1_loading ? 1.0 : 0.0;
      c.strain = s.probe_strain;
      cases.push_back(c);
    }
  }
  return cases;
}

std::vector<CaseResult> run_cases(const std::string& path, std::uint64_t seed, const std::vector<CaseSpec>& cases,
                                  const CaseSettings& settings, double* read_seconds, stiff::StaticSolveResult* frozen) {
  const auto t_read = Clock::now();
  const stiff::CheckpointNetwork read = stiff::read_checkpoint_network(path);
  const dem::Checkpoint& cp = read.checkpoint;
  const stiff::ContactNetwork& base = read.network;
  if (!cp.meta.star_point)
    throw std::runtime_error(path + ": /observables/star_point is missing (not a star-point checkpoint)");
  const dem::StarPoint& star = *cp.meta.star_point;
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
    if (spec.method == CaseMethod::static_solve) {
      stiff::ContactNetwork net = base;
      const stiff::CapCount cap =
          stiff::mark_sliding_at_cap(net, spec.contacts == stiff::ContactMode::sliding ? spec.cap_tolerance : 0.0);
      stiff::SolveOptions o;
      o.contacts = spec.contacts;
      o.direction = spec.direction;
      o.geometric = spec.geometric;
      o.consistent = spec.consistent;
      if (spec.iterative_tolerance > 0) {
        o.backend = stiff::Backend::bicgstab;
        o.iterative.tolerance = spec.iterative_tolerance;
      }
      // The active set of each column is that of the increment's sense in the probes' convention:
      // loading +11 +22 -33 +23 +13 +12 (continuing the triaxial path), unloading the reverse.
      for (int m = 0; m < 6; ++m) o.column_sign[m] = dem::probe_sign(probe_direction(spec.direction), m);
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
      if (estimates_case(spec)) {
        const bool sliding_loading = o.contacts == stiff::ContactMode::sliding && o.direction == stiff::Direction::loading;
        try {
          for (auto& e : stiff::theory_estimates(net, o, settings.estimates)) {
            nlohmann::json j = stiff::estimate_json(e, r.A, sliding_loading);
            row.estimates.push_back({std::move(e), std::move(j)});
          }
        } catch (const std::exception& e) {
          throw std::runtime_error(path + ": theory estimates of " + spec.name + ": " + e.what());
        }
      }
    } else {
      dem::Engine engine = dem::engine_from_checkpoint(cp, path, spec.mu);
      dem::ProbeSettings s;
      s.direction = probe_direction(spec.direction);
      s.strain = spec.strain;
      s.tolerance = settings.probe_tolerance;
      const dem::ProbeResult r = dem::run_probes(engine, s);
      row.seconds = seconds_since(t0);
      row.A = r.A;
      row.report = stiff::tensor_report_json(r.A);
      row.report["method"] = "DEM probes";
      row.report["options"] = {{"mu", r.friction}, {"direction", dem::to_string(s.direction)}, {"strain", s.strain},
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
