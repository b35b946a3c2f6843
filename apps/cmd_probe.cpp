// granstiff probe CHECKPOINT [--mu MU] --direction loading|unloading --strain SIZE [--tolerance UFR]
//                 [--strain-steps N] [--max-steps N] [--unload-first SIZE] [--reload-fraction F] [--unload-steps N]
//                 [--keep-drift] [--compare frozen|sliding]
//                 [--threads N] [--json] [--out FILE.h5]
// DEM incremental probes from a checkpoint (libdem/protocol/probe.hpp, docs/probes.md), reported in the
// same form as `granstiff solve`.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "apps/commands.hpp"
#include "apps/tensor_summary.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libdem/protocol/probe.hpp"
#include "libdem/protocol/scene.hpp"
#include "libdem/protocol/stages.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/network/plausibility.hpp"
#include "libstiff/solve/probe_sets.hpp"
#include "libstiff/solve/report.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"

namespace granstiff {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct ProbeArgs {
  std::string checkpoint, direction = "loading", out, compare;
  double mu = -1, strain = 1e-6, tolerance = 1e-7, prerelax = 0.1;
  double unload_first = -1, reload_fraction = 0.5;  // unload_first < 0: the default (dem::default_unload_factor x strain when unloading, else 0)
  std::int64_t strain_steps = 100, max_steps = 200000, unload_steps = 1000;
  int threads = 0;
  bool keep_drift = false, json = false;
};

const char* sign_text(double x) { return x > 0 ? "+" : "-"; }

json vector6_json(const dem::Vector6& v) {
  json a = json::array();
  for (int m = 0; m < 6; ++m) a.push_back(v[m]);
  return a;
}

json changes_json(const dem::ContactChanges& c) {
  return {{"contacts_before", c.contacts_before}, {"contacts_after", c.contacts_after},
          {"at_cap_before", c.at_cap_before},     {"at_cap_after", c.at_cap_after},
          {"slid", c.slid},                       {"started_sliding", c.started_sliding},
          {"stopped_sliding", c.stopped_sliding},
          {"opened", c.opened},                   {"closed", c.closed}};
}

json run_json(const dem::ProbeRun& r) {
  return {{"steps", r.steps},
          {"strain_steps", r.strain_steps},
          {"converged", r.converged},
          {"unbalanced_force_ratio", r.unbalanced_force_ratio},
          {"seconds", r.seconds},
          {"contacts", changes_json(r.changes)}};
}

// Relative difference per component, over the components larger than 5% of the largest.
struct Comparison {
  double worst_significant = 0, worst_overall = 0, frobenius = 0;
  stiff::Matrix6 relative = stiff::Matrix6::Zero();
};
Comparison compare(const stiff::Matrix6& probe, const stiff::Matrix6& solve) {
  Comparison c;
  const double scale = solve.cwiseAbs().maxCoeff();
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 6; ++k) {
      const double d = probe(i, k) - solve(i, k);
      c.worst_overall = std::max(c.worst_overall, std::abs(d) / scale);
      if (std::abs(solve(i, k)) > 0.05 * scale) {
        c.relative(i, k) = d / solve(i, k);
        c.worst_significant = std::max(c.worst_significant, std::abs(c.relative(i, k)));
      }
    }
  c.frobenius = stiff::frobenius_norm(probe - solve) / stiff::frobenius_norm(solve);
  return c;
}

void print_summary(const dem::ProbeResult& r, const json& j, const std::string& path) {
  const auto& s = r.settings;
  std::printf("%s: DEM probes, mu %.3g, %s, strain %.1e over %lld steps, relaxed to unbalanced force ratio %.1e "
              "(cap %lld steps), drift %s\n",
              path.c_str(), r.friction, dem::to_string(s.direction).c_str(), s.strain,
              static_cast<long long>(s.strain_steps), s.tolerance, static_cast<long long>(s.max_steps),
              s.subtract_drift ? "subtracted (zero-increment probe)" : "NOT subtracted");
  std::printf("  particles %lld, contacts %lld (%lld at the Coulomb cap), p = %.4g kPa, unbalanced force ratio %.2e "
              "at the start\n",
              static_cast<long long>(r.n_particles), static_cast<long long>(r.n_contacts),
              static_cast<long long>(r.n_sliding), r.pressure / 1e3, r.unbalanced_force_ratio);
  if (s.prerelax_factor > 0)
    std::printf("  pre-relaxed to ufr %.1e: %lld steps, %.2f s, stress change %.3g Pa, %lld contacts slid\n",
                r.prerelaxation.unbalanced_force_ratio, static_cast<long long>(r.prerelaxation.steps),
                r.prerelaxation.seconds, r.prerelaxation.stress_change.norm(),
                static_cast<long long>(r.prerelaxation.changes.slid));
  if (s.unload_first > 0) {
    const auto& u = r.unload;
    const auto& b = r.reload;
    std::printf("  unloaded first (isochoric, eps33 + x, eps11 = eps22 - x/2): x = +%.1e then %.1e, %lld steps each, "
                "relaxed to ufr %.1e: %lld + %lld steps, %.2f s; contacts at the Coulomb cap %lld -> %lld -> %lld, "
                "slid %lld then %lld; p %+.3g Pa\n",
                s.unload_first, -s.reload_fraction * s.unload_first, static_cast<long long>(s.unload_steps),
                r.unbalanced_force_ratio, static_cast<long long>(u.steps), static_cast<long long>(b.steps),
                u.seconds + b.seconds, static_cast<long long>(u.changes.at_cap_before),
                static_cast<long long>(u.changes.at_cap_after), static_cast<long long>(b.changes.at_cap_after),
                static_cast<long long>(u.changes.slid), static_cast<long long>(b.changes.slid),
                -(u.stress_change + b.stress_change).trace() / 3.0);
  }
  std::printf("  contacts: slid = flagged sliding at some step; started = slid, not at the cap before; stopped = at "
              "the cap before, inside the cone after\n");
  std::printf("  column  increment  steps  final ufr   time(s)  at cap   slid  started  stopped  opened  closed  "
              "|drift|/|dsigma|\n");
  for (const auto& c : r.columns) {
    if (!c.done) continue;
    const auto& ch = c.run.changes;
    std::printf("  %-6s  %s%.1e  %6lld  %.2e%s  %7.2f  %6lld  %5lld  %7lld  %7lld  %6lld  %6lld  %.2e\n",
                dem::probe_column_names[c.column], sign_text(c.increment), std::abs(c.increment),
                static_cast<long long>(c.run.steps), c.run.unbalanced_force_ratio, c.run.converged ? " " : "!",
                c.run.seconds, static_cast<long long>(ch.at_cap_after), static_cast<long long>(ch.slid),
                static_cast<long long>(ch.started_sliding), static_cast<long long>(ch.stopped_sliding),
                static_cast<long long>(ch.opened), static_cast<long long>(ch.closed),
                c.drift.norm() / std::max(c.stress_change.norm(), 1e-300));
  }
  if (s.subtract_drift) {
    const auto& z = r.zero;
    std::printf("  zero    0         %6lld  %.2e   %7.2f  %6lld  %5lld  %7lld  %7lld  %6lld  %6lld\n",
                static_cast<long long>(z.steps), z.unbalanced_force_ratio, z.seconds,
                static_cast<long long>(z.changes.at_cap_after), static_cast<long long>(z.changes.slid),
                static_cast<long long>(z.changes.started_sliding), static_cast<long long>(z.changes.stopped_sliding),
                static_cast<long long>(z.changes.opened), static_cast<long long>(z.changes.closed));
  }
  print_mandel(r.A);
  print_ti_constants(j);
  const auto& iso = j["isotropic"];
  std::printf("  distance from it %.3e; major symmetry defect %.3e; bulk %.4f GPa, shear %.4f GPa\n",
              j["ti_distance"].get<double>(), j["major_symmetry_defect"].get<double>(),
              iso["bulk_modulus"].get<double>() / 1e9, iso["shear_modulus"].get<double>() / 1e9);
  if (j.contains("static_solve")) {
    const auto& c = j["static_solve"];
    std::printf("  vs static solve of the probed state (%s, %s, geometric on%s): |A_probe - A_solve|/|A_solve| = %.3e; worst component "
                "(|A| > 5%% of max) %.3e; worst over all / max|A| %.3e; the solve's major symmetry defect %.3e; "
                "solve %.2f s\n",
                c["contacts"].get<std::string>().c_str(), c["direction"].get<std::string>().c_str(),
                c["consistent"].get<bool>() ? ", consistent" : "", c["relative_difference"].get<double>(),
                c["worst_significant_component"].get<double>(), c["worst_component_over_max"].get<double>(),
                c["major_symmetry_defect"].get<double>(), c["seconds"].get<double>());
    std::printf("  relative difference per component (Voigt; 0 where |A| < 5%% of max):\n");
    for (const auto& row : c["relative_difference_per_component"]) {
      std::printf("   ");
      for (const auto& x : row) std::printf(" %10.2e", x.get<double>());
      std::printf("\n");
    }
    if (c.contains("on_probe_sliding_sets")) {
      const auto& ps = c["on_probe_sliding_sets"];
      std::printf("  vs the solve on each column's own probe sliding set: |A_probe - A_solve|/|A_solve| = %.3e, worst "
                  "component %.3e (%.2f s)\n  per column: contacts sliding probe / consistent solve, difference "
                  "(consistent solve's):\n   ",
                  ps["relative_difference"].get<double>(), ps["worst_significant_component"].get<double>(),
                  ps["seconds"].get<double>());
      for (const auto& col : ps["columns"])
        std::printf(" %s %zu/%d %.1e (%.1e)", col["column"].get<std::string>().c_str(), col["n_sliding_probe"].get<std::size_t>(),
                    col["n_sliding_consistent_solve"].get<int>(), col["relative_difference"].get<double>(),
                    col["relative_difference_consistent_solve"].get<double>());
      std::printf("\n");
    }
  }
  const auto& t = j["timings"];
  std::printf("  time (s): read %.3f, probes %.2f, zero probe %.2f, total %.2f (%d threads)\n", t["read"].get<double>(),
              t["probes"].get<double>(), t["zero_probe"].get<double>(), t["total"].get<double>(), omp_get_max_threads());
  for (const auto& w : j["warnings"]) std::printf("  warning: %s\n", w.get<std::string>().c_str());
}

}  // namespace

void register_probe(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "probe",
      "DEM incremental probes from a checkpoint: for each strain column (11 22 33 23 13 12) a small increment of "
      "the cell's homogeneous deformation, relaxation at fixed cell, and the stress increment minus that of a "
      "zero-increment probe of the same number of steps; A_ij(kl) = d sigma_ij / (signed increment), the "
      "components of libstiff's A (a shear column's increment is an engineering shear strain). Signs: loading "
      "continues the triaxial path (axis 3 compressed): +11 +22 -33 +23 +13 +12; unloading reverses every one: "
      "-11 -22 +33 -23 -13 -12. Output as `granstiff solve` (docs/probes.md).");
  auto a = std::make_shared<ProbeArgs>();
  cmd->add_option("checkpoint", a->checkpoint, "Checkpoint file (.h5)")->required();
  cmd->add_option("--mu", a->mu, "Friction during the probes (default: the checkpoint's; 1: all contacts stick)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--direction", a->direction,
                  "loading (+11 +22 -33 +23 +13 +12) or unloading (-11 -22 +33 -23 -13 -12)")
      ->check(CLI::IsMember({"loading", "unloading"}));
  cmd->add_option("--strain", a->strain, "Size of each column's strain increment (default 1e-6)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--tolerance", a->tolerance,
                  "Relax until the unbalanced force ratio (mean |net force| / mean |contact force|) is below this "
                  "(default 1e-7)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--strain-steps", a->strain_steps, "Steps over which the increment is applied (default 100)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-steps", a->max_steps, "Cap on the steps of one probe, straining included (default 200000)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--prerelax", a->prerelax,
                  "Relax the checkpoint's state to this factor times the tolerance before probing (default 0.1; "
                  "0: probe the state as stored)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--unload-first", a->unload_first,
                  "Unloading only: first reverse the triaxial path by this isochoric strain (eps33 += SIZE, eps11 "
                  "and eps22 -= SIZE/2), relax, reload by --reload-fraction of it, relax, and probe from there, so "
                  "that the contacts that slid along the path, or in the unload, sit inside the Coulomb cone "
                  "(default: 20 x --strain when unloading; 0: off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--reload-fraction", a->reload_fraction,
                  "With --unload-first: then strain forward again by this fraction of it, into the middle of the "
                  "unload-reload loop (default 0.5; 0: probe at the end of the unload)")
      ->check(CLI::Range(0.0, 0.999));
  cmd->add_option("--unload-steps", a->unload_steps, "Steps over which --unload-first is applied (default 1000)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--keep-drift", a->keep_drift, "Do not run the zero-increment probe (A then includes the drift)");
  cmd->add_option("--compare", a->compare,
                  "Also run the static solve (frozen, or sliding --consistent; the probe's direction, prestress "
                  "terms on) and print the differences")
      ->check(CLI::IsMember({"frozen", "sliding"}));
  cmd->add_option("--threads", a->threads, "OpenMP threads (default: the scene's, else all cores)");
  cmd->add_flag("--json", a->json, "Print one JSON object (documented in docs/probes.md)");
  cmd->add_option("--out", a->out, "Also store the tensors and the report in this HDF5 file");
  cmd->callback([a] {
    const auto t0 = Clock::now();
    dem::Checkpoint c = dem::read_checkpoint(a->checkpoint);
    const dem::Scene scene = dem::parse_scene(c.meta.scene_text, a->checkpoint + ":/parameters/scene");
    const int threads = a->threads > 0 ? a->threads : scene.threads;
    if (threads > 0) omp_set_num_threads(threads);
    if (c.state.pair_forces.overlap.empty())
      throw std::runtime_error(a->checkpoint + ": the checkpoint's state has no contacts");
    // The probes integrate from the stored forces and time step: a state that is no packing, or
    // forces that are not its own, would give stress 0 or NaN that look like answers.
    try {
      stiff::check_plausible_state(c.state, dem::HertzMindlin::of(c.meta.material, c.state.friction));
      stiff::check_stored_forces(c.state);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(a->checkpoint + ": " + e.what());
    }
    const double read_seconds = since(t0);
    const double checkpoint_mu = c.state.friction;
    dem::Engine engine = dem::engine_from_checkpoint(c, a->checkpoint, a->mu);
    dem::ProbeSettings s;
    s.direction = dem::parse_probe_direction(a->direction);
    const bool unloading = s.direction == dem::ProbeDirection::unloading;
    if (a->unload_first > 0 && !unloading)
      throw std::invalid_argument((std::ostringstream() << "--unload-first " << a->unload_first).str() +
                                  ": reverses the path before unloading probes; it needs --direction unloading");
    s.unload_first = a->unload_first >= 0 ? a->unload_first : unloading ? dem::default_unload_factor * a->strain : 0.0;
    s.unload_steps = a->unload_steps;
    s.reload_fraction = a->reload_fraction;
    s.strain = a->strain;
    s.tolerance = a->tolerance;
    s.strain_steps = a->strain_steps;
    s.max_steps = a->max_steps;
    s.subtract_drift = !a->keep_drift;
    s.prerelax_factor = a->prerelax;
    const auto progress = [&](int m, const dem::ProbeRun& r) {
      if (a->json) return;
      std::fprintf(stderr, "probe %s: %lld steps, ufr %.2e, %.2f s%s\n",
                   m == -4 ? "reload" : m == -3 ? "unload" : m == -2 ? "pre-relaxation" : m < 0 ? "zero" : dem::probe_column_names[m],
                   static_cast<long long>(r.steps), r.unbalanced_force_ratio, r.seconds,
                   r.converged || m < 0 ? "" : " (tolerance not reached)");
    };
    const auto tp = Clock::now();
    const dem::ProbeResult r = dem::run_probes(engine, s, progress);
    const double probe_seconds = since(tp);

    json j = stiff::tensor_report_json(r.A);
    j["source"] = a->checkpoint;
    j["units"] = "SI (Pa for stresses and stiffnesses); tension positive";
    j["method"] = "DEM probes";
    j["options"] = {{"mu", r.friction},
                    {"checkpoint_mu", checkpoint_mu},
                    {"direction", dem::to_string(s.direction)},
                    {"strain", s.strain},
                    {"strain_steps", s.strain_steps},
                    {"tolerance", s.tolerance},
                    {"max_steps", s.max_steps},
                    {"subtract_drift", s.subtract_drift},
                    {"prerelax_factor", s.prerelax_factor},
                    {"unload_first", s.unload_first},
                    {"reload_fraction", s.reload_fraction},
                    {"unload_steps", s.unload_steps}};
    if (s.unload_first > 0) {
      json unload = run_json(r.unload), reload = run_json(r.reload);
      unload["strain"] = stiff::matrix_json(s.unload_first * dem::unload_unit_strain());
      unload["stress_change"] = stiff::matrix_json(r.unload.stress_change);
      reload["strain"] = stiff::matrix_json(-s.reload_fraction * s.unload_first * dem::unload_unit_strain());
      reload["stress_change"] = stiff::matrix_json(r.reload.stress_change);
      j["unload_first"] = {{"unload", unload}, {"reload", reload}};
    }
    if (s.prerelax_factor > 0) {
      j["prerelaxation"] = run_json(r.prerelaxation);
      j["prerelaxation"]["stress_change"] = stiff::matrix_json(r.prerelaxation.stress_change);
    }
    j["A_raw"] = stiff::tensor_report_json(r.A_raw)["A"];
    j["A_raw_mandel"] = stiff::tensor_report_json(r.A_raw)["A_mandel"];
    json cols = json::array();
    for (const auto& col : r.columns) {
      if (!col.done) continue;
      json cj = run_json(col.run);
      cj["column"] = dem::probe_column_names[col.column];
      cj["increment"] = col.increment;
      cj["stress_change"] = vector6_json(col.stress_change);
      cj["drift"] = vector6_json(col.drift);
      cols.push_back(cj);
    }
    j["columns"] = cols;
    j["column_signs"] = {{"loading", "+11 +22 -33 +23 +13 +12"}, {"unloading", "-11 -22 +33 -23 -13 -12"},
                         {"shear", "engineering shear strain (tensor strain / 2 on both entries)"}};
    if (s.subtract_drift) j["zero_probe"] = run_json(r.zero);
    j["stress"] = stiff::matrix_json(r.stress);
    j["pressure"] = r.pressure;
    j["n_particles"] = r.n_particles;
    j["n_contacts"] = r.n_contacts;
    j["n_sliding"] = r.n_sliding;
    j["unbalanced_force_ratio"] = r.unbalanced_force_ratio;
    // NaN converges to nothing: a non-finite A is never reported as converged.
    const bool finite = r.A.allFinite() && r.stress.allFinite();
    j["converged"] = r.converged && finite;
    json warnings = json::array();
    if (!finite) warnings.push_back("the probes gave a non-finite A or stress: no stiffness of this state");
    for (const auto& col : r.columns)
      if (col.done && !col.run.converged)
        warnings.push_back(std::string("column ") + dem::probe_column_names[col.column] +
                           ": unbalanced force ratio " + std::to_string(col.run.unbalanced_force_ratio) +
                           " above the tolerance after the cap of " + std::to_string(s.max_steps) +
                           " steps (raise --max-steps or --tolerance)");
    for (const auto* run : {&r.unload, &r.reload})
      if (s.unload_first > 0 && run->steps > 0 && !run->converged)
        warnings.push_back(std::string("unload-first: the ") + (run == &r.unload ? "unload" : "reload") +
                           " did not relax to its tolerance within " + std::to_string(run->steps) +
                           " steps (unbalanced force ratio " + std::to_string(run->unbalanced_force_ratio) +
                           "; raise --max-steps)");
    stiff::Matrix6 A_solve;
    if (!a->compare.empty()) {
      const auto ts = Clock::now();
      stiff::SolveOptions o;
      o.contacts = stiff::parse_contact_mode(a->compare);
      o.direction = s.direction == dem::ProbeDirection::loading ? stiff::Direction::loading : stiff::Direction::unloading;
      o.consistent = o.contacts == stiff::ContactMode::sliding;
      // The state the probes started from (after the pre-relaxation), at the probes' friction.
      const stiff::StaticSolveResult sr = stiff::static_solve(stiff::network_from_state(r.start, engine.law()), o);
      const Comparison cmp = compare(r.A, sr.A);
      json rel = json::array();
      for (int i = 0; i < 6; ++i) {
        json row = json::array();
        for (int k = 0; k < 6; ++k) row.push_back(cmp.relative(i, k));
        rel.push_back(row);
      }
      j["static_solve"] = {{"contacts", stiff::to_string(o.contacts)},
                           {"direction", stiff::to_string(o.direction)},
                           {"consistent", o.consistent},
                           {"A_mandel", stiff::tensor_report_json(sr.A)["A_mandel"]},
                           {"major_symmetry_defect", stiff::major_symmetry_defect(sr.A)},
                           {"relative_difference", cmp.frobenius},
                           {"worst_significant_component", cmp.worst_significant},
                           {"worst_component_over_max", cmp.worst_overall},
                           {"relative_difference_per_component", rel},
                           {"seconds", since(ts)}};
      A_solve = sr.A;
      if (o.contacts == stiff::ContactMode::sliding && s.direction == dem::ProbeDirection::loading) {
        // The same comparison with the contact states the probes saw: column m solved with
        // exactly the contacts probe column m flagged sliding (one factorisation per column).
        const auto tp = Clock::now();
        const stiff::ProbeSetSolve ps =
            stiff::solve_on_probe_sliding_sets(stiff::network_from_state(r.start, engine.law()), r, o);
        const Comparison same = compare(r.A, ps.A);
        json columns = json::array();
        for (int m = 0; m < 6; ++m)
          columns.push_back({{"column", dem::probe_column_names[m]},
                             {"n_sliding_probe", ps.n_sliding[m]},
                             {"n_sliding_consistent_solve", sr.consistency[m].n_sliding_assumed},
                             {"relative_difference", (ps.A.col(m) - r.A.col(m)).norm() / r.A.col(m).norm()},
                             {"relative_difference_consistent_solve", (sr.A.col(m) - r.A.col(m)).norm() / r.A.col(m).norm()}});
        j["static_solve"]["on_probe_sliding_sets"] = {{"A_mandel", stiff::tensor_report_json(ps.A)["A_mandel"]},
                                                      {"relative_difference", same.frobenius},
                                                      {"worst_significant_component", same.worst_significant},
                                                      {"columns", columns},
                                                      {"seconds", since(tp)}};
      }
    }
    j["warnings"] = warnings;
    j["timings"] = {{"read", read_seconds}, {"probes", probe_seconds - r.zero.seconds}, {"zero_probe", r.zero.seconds},
                    {"total", since(t0)}};
    if (!a->out.empty()) {
      std::vector<std::pair<std::string, stiff::Matrix6>> tensors{{"A", r.A}, {"A_raw", r.A_raw}};
      if (!a->compare.empty()) tensors.emplace_back("A_static_solve", A_solve);
      stiff::write_tensors_h5(a->out, tensors, j);
    }
    if (a->json) std::cout << j.dump(2) << "\n";
    else print_summary(r, j, a->checkpoint);
  });
}

}  // namespace granstiff
