// granstiff solve CHECKPOINT --contacts frozen|sliding --direction loading|unloading
//                 [--geometric on|off] [--consistent] [--solver auto|cholmod|mumps|umfpack|eigen|iterative|cg|bicgstab|gmres]
//                 [--tolerance T] [--max-iterations N] [--preconditioner auto|jacobi|block-jacobi|ichol|ilut]
//                 [--estimates LIST] [--json] [--out FILE.h5]
// The static solve of a checkpoint's contact network (libstiff, docs/stiffness.md), and beside it the
// theory's estimates of the same network (docs/theory.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "apps/commands.hpp"
#include "apps/progress.hpp"
#include "apps/tensor_summary.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/report.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "libstiff/theory/estimate_set.hpp"

namespace granstiff {

namespace {

struct SolveArgs {
  std::string checkpoint, contacts = "frozen", direction = "loading", geometric = "on", solver = "auto", out;
  std::string preconditioner = "auto";
  std::string estimates = "all";
  double tolerance = 1e-8;
  int max_iterations = 0;
  bool consistent = false, json = false;
};

void print_summary(const stiff::StaticSolveResult& r, const nlohmann::json& j, const std::string& path) {
  std::printf("%s: static solve, contacts %s, %s, prestress terms %s\n", path.c_str(),
              stiff::to_string(r.options.contacts).c_str(), stiff::to_string(r.options.direction).c_str(),
              r.options.geometric ? "on" : "off");
  std::printf("  particles %zu, contacts %zu (%zu carry force), rattlers %zu (%d passes), unknowns %zu%s\n",
              r.n_particles, r.n_contacts, r.n_active_contacts, r.n_rattlers, r.rattler_passes, r.n_unknowns,
              r.rotations ? " (translations and rotations)" : " (translations only)");
  std::printf("  p = %.4g kPa, sliding contacts %zu, unbalanced force ratio %.2e\n", r.pressure / 1e3, r.n_sliding,
              r.unbalanced_force_ratio);
  print_mandel(r.A);
  print_ti_constants(j);
  std::printf("  distance from it %.3e; major symmetry defect %.3e (affine %.3e)\n", j["ti_distance"].get<double>(),
              j["major_symmetry_defect"].get<double>(), j["major_symmetry_defect_affine"].get<double>());
  const auto& iso = j["isotropic"];
  std::printf("  bulk %.4f GPa (Reuss bound %.4f, affine %.4f), shear %.4f GPa (affine %.4f)\n",
              iso["bulk_modulus"].get<double>() / 1e9, iso["bulk_modulus_reuss_bound"].get<double>() / 1e9,
              iso["bulk_modulus_affine"].get<double>() / 1e9, iso["shear_modulus"].get<double>() / 1e9,
              iso["shear_modulus_affine"].get<double>() / 1e9);
  std::printf("  solver %s, %s, ordering %s, rcond %.2e, residual %.2e, backward error %.2e\n",
              r.solver.backend.c_str(), r.solver.method.c_str(), r.solver.ordering.c_str(), r.solver.rcond, r.residual,
              r.solver.residual);
  if (stiff::is_iterative(r.options.backend))
    std::printf("  iterative: preconditioner %s, tolerance %.1e, relative residual %.2e, iterations %d (max over "
                "columns, cap %d)%s\n",
                r.solver.preconditioner.c_str(), r.solver.tolerance, r.solver.relative_residual, r.solver.iterations,
                r.solver.max_iterations, r.solver.converged ? "" : ", NOT CONVERGED");
  std::printf("  floppy spin modes %zu (tethered)%s%s\n", r.floppy_modes.size(),
              r.singular ? "; K singular beyond them: tethered globally" : "",
              r.defined ? "" : "; THE LOAD EXCITES FLOPPY MODES: A IS NOT DETERMINED");
  std::printf("  share of A on soft stiffnesses (max over columns): global tether %.2e, nearly floppy modes %.2e\n",
              *std::max_element(r.tether_share.begin(), r.tether_share.end()),
              *std::max_element(r.soft_mode_share.begin(), r.soft_mode_share.end()));
  if (r.options.contacts == stiff::ContactMode::sliding) {
    std::printf("  consistency per strain column (11 22 33 23 13 12): stop sliding / start sliding / opening at %.0e"
                " / solves\n   ",
                r.options.probe_strain);
    for (const auto& c : r.consistency)
      std::printf(" %d/%d/%d/%d%s", c.n_stop_sliding, c.n_start_sliding, c.n_opening, c.iterations,
                  c.converged ? "" : "(not converged)");
    std::printf("\n");
  }
  const auto& t = j["timings"];
  std::printf("  time (s): read %.3f, rattlers %.3f, assembly %.3f, ordering %.3f, factorisation %.3f, solves %.3f, "
              "checks %.3f, tensor %.3f, total %.3f\n",
              t["read"].get<double>(), t["rattlers"].get<double>(), t["assembly"].get<double>(),
              t["ordering"].get<double>(), t["factorisation"].get<double>(), t["solves"].get<double>(), t["checks"].get<double>(),
              t["tensor"].get<double>(), t["total"].get<double>());
  for (const auto& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
}

// The estimates' block: the split of A1133 and A3311 the study reads, and where the defect comes from.
void print_estimates(const std::vector<stiff::TheoryEstimate>& asked, const nlohmann::json& estimates) {
  if (asked.empty()) return;
  std::printf("  theory estimates (docs/theory.md; error = ||A_est - A||/||A|| against this solve), GPa:\n");
  for (const auto& est : asked) {
    const std::string& name = est.name;
    const auto& e = estimates[name];
    const auto& ti = e["ti_constants"];
    const auto& s = e["symmetry"];
    auto value = [](const nlohmann::json& v) { return v.is_null() ? std::nan("") : v.get<double>(); };
    std::printf("    %-12s %7.3f s  error %.2e  A1111 %.4f A3333 %.4f A1133 %.4f A3311 %.4f A2323 %.4f  defect %.2e "
                "(affine part %.2e, fluctuation part %.2e, floor %.2e)",
                name.c_str(), e["seconds"].get<double>(), value(e["error"]), ti["A1111"].get<double>() / 1e9,
                ti["A3333"].get<double>() / 1e9, ti["A1133"].get<double>() / 1e9, ti["A3311"].get<double>() / 1e9,
                ti["A2323"].get<double>() / 1e9, value(s["defect"]), value(s["affine_defect"]),
                value(s["fluctuation_defect"]), value(s["floor"]));
    if (e.contains("admissibility"))
      std::printf(", inadmissible %.3f", e["admissibility"]["inadmissible_fraction"].get<double>());
    std::printf("\n");
  }
}

}  // namespace

void register_solve(CLI::App& app) {
  auto* cmd = app.add_subcommand("solve", "Static solve of a checkpoint's contact network: A_ijkl, major symmetry, "
                                          "transversely isotropic constants, with diagnostics.");
  auto a = std::make_shared<SolveArgs>();
  cmd->add_option("checkpoint", a->checkpoint, "Checkpoint file (.h5)")->required();
  cmd->add_option("--contacts", a->contacts, "frozen: every contact sticks (a frictionless state's with the Mindlin "
                                             "K_T of mu = 1); sliding: contacts at the Coulomb limit keep sliding in "
                                             "loading")
      ->check(CLI::IsMember({"frozen", "sliding"}));
  cmd->add_option("--direction", a->direction, "loading or unloading (sliding contacts stick in unloading)")
      ->check(CLI::IsMember({"loading", "unloading"}));
  cmd->add_option("--geometric", a->geometric, "prestress (geometric) terms: on or off")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_flag("--consistent", a->consistent, "iterate each strain column's slip states until they agree "
                                               "with the solved increment");
  cmd->add_option("--solver", a->solver,
                  "auto (CHOLMOD if K is symmetric, else MUMPS), cholmod, mumps, umfpack, eigen; iterative (cg if K is "
                  "symmetric, else bicgstab), cg, bicgstab, gmres; gamg (CG or GMRES with PETSc's algebraic multigrid, "
                  "the fastest to a --tolerance on large packings)")
      ->check(CLI::IsMember({"auto", "cholmod", "mumps", "umfpack", "eigen", "iterative", "cg", "bicgstab", "gmres", "gamg"}));
  cmd->add_option("--tolerance", a->tolerance,
                  "iterative solvers: relative residual ||K x - b|| / ||b|| per strain column (default 1e-8)")
      ->check(CLI::Range(1e-16, 0.5));
  cmd->add_option("--max-iterations", a->max_iterations, "iterative solvers: cap per strain column (0: 2 x unknowns)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--preconditioner", a->preconditioner,
                  "iterative solvers: auto (block-jacobi, for every solver), jacobi, block-jacobi, ichol (for a symmetric K), ilut (not with cg)")
      ->check(CLI::IsMember({"auto", "jacobi", "block-jacobi", "ichol", "ilut"}));
  cmd->add_option("--estimates", a->estimates,
                  "Theory estimates beside the solve, comma-separated: affine, pair, statistical, closed_form; all "
                  "(default) or none (docs/theory.md)");
  cmd->add_flag("--json", a->json, "Print one JSON object (documented in docs/stiffness.md)");
  cmd->add_option("--out", a->out, "Also store the tensors and the report in this HDF5 file");
  cmd->callback([a] {
    stiff::SolveOptions o;
    o.contacts = stiff::parse_contact_mode(a->contacts);
    o.direction = stiff::parse_direction(a->direction);
    o.geometric = a->geometric == "on";
    o.consistent = a->consistent;
    o.backend = stiff::parse_backend(a->solver);
    o.iterative.tolerance = a->tolerance;
    o.iterative.max_iterations = a->max_iterations;
    o.iterative.preconditioner = stiff::parse_preconditioner(a->preconditioner);
    const std::vector<stiff::EstimateKind> kinds = stiff::parse_estimate_list(a->estimates);
    const auto t0 = std::chrono::steady_clock::now();
    // Frozen means every contact sticks: a frictionless state's contacts get the Mindlin K_T of
    // mu = 1 (with no stored tangential force), not K_T = 0 (a central-force network).
    stiff::CheckpointNetwork read = stiff::read_checkpoint_network(a->checkpoint);
    const bool frictionless_frozen = o.contacts == stiff::ContactMode::frozen && read.checkpoint.state.friction == 0.0;
    if (frictionless_frozen)
      read.network = stiff::network_from_state(read.checkpoint.state,
                                               dem::HertzMindlin::of(read.checkpoint.meta.material, 1.0));
    const stiff::ContactNetwork& net = read.network;
    const double read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (net.n_contacts() == 0) throw std::runtime_error(a->checkpoint + ": /contacts holds no touching contact");
    stiff::StaticSolveResult r;
    ProgressBar bar;  // drawn only on a terminal
    o.progress = [&bar](double fraction, const std::string& phase) { bar.update(fraction, phase, true); };
    try {
      r = stiff::static_solve(net, o);
    } catch (const std::invalid_argument& e) {
      bar.finish();
      throw std::runtime_error(a->checkpoint + ": " + e.what());
    }
    bar.finish();
    r.options.progress = nullptr;
    if (frictionless_frozen)
      r.warnings.insert(r.warnings.begin(),
                        "the state is frictionless: frozen gives every contact the sticking (Mindlin) K_T of mu = 1 "
                        "with no stored tangential force");
    nlohmann::json j = stiff::report_json(r, a->checkpoint, read_seconds);
    // The estimates of the network the solve used, in its contact states (the active-set iteration
    // of --consistent aside: they take the contacts at the cap as sliding).
    std::vector<stiff::TheoryEstimate> estimates;
    try {
      estimates = stiff::theory_estimates(net, o, kinds);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(a->checkpoint + ": " + e.what());
    }
    const bool sliding_loading = o.contacts == stiff::ContactMode::sliding && o.direction == stiff::Direction::loading;
    j["estimates"] = nlohmann::json::object();
    for (const auto& e : estimates) j["estimates"][e.name] = stiff::estimate_json(e, r.A, sliding_loading);
    if (!a->out.empty()) stiff::write_report_h5(a->out, r, j);
    if (a->json) {
      std::cout << j.dump(2) << "\n";
    } else {
      print_summary(r, j, a->checkpoint);
      print_estimates(estimates, j["estimates"]);
    }
  });
}

}  // namespace granstiff
