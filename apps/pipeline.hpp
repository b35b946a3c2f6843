#pragma once
// `granstiff pipeline` (apps/cmd_pipeline.cpp): the cases analysed at every star point
// (pipeline_cases.cpp) and the files they are collected into (pipeline_results.cpp).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "libdem/io/checkpoint.hpp"
#include "libdem/engine/engine.hpp"
#include "libstiff/solve/accuracy.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "libstiff/theory/estimate_set.hpp"

namespace granstiff::pipeline {

// The analyses of a star point. The names (case_name) are written here only: results.csv,
// results.h5 and pipeline.json carry them, and the report reads them from there.
enum class CaseKind {
  frozen,                      // mu = 1, prestress terms on: the tangent the DEM probes at mu = 1 measure
  frozen_geometric_off,        // mu = 1, prestress terms off: the classical symmetric-K estimate
  sliding_loading,             // contacts at the cap keep sliding in every column
  sliding_loading_consistent,  // active set iterated per strain column
  sliding_unloading,           // contacts at the cap stick
  sliding_loading_tolerance,   // sliding loading at another cap tolerance (--compare-tolerances)
  probe_mu1_loading,           // DEM probes, mu = 1
  probe_loading,               // DEM probes, the checkpoint's mu
};
enum class CaseMethod { static_solve, probes };

// One analysis of one star point: a static solve or a set of DEM probes.
struct CaseSpec {
  CaseKind kind = CaseKind::frozen;
  std::string name;            // case_name(kind, cap_tolerance)
  CaseMethod method = CaseMethod::static_solve;
  stiff::ContactMode contacts = stiff::ContactMode::frozen;  // static
  stiff::Direction direction = stiff::Direction::loading;
  bool geometric = true;       // prestress terms (static)
  bool consistent = false;     // active-set iteration (static, sliding)
  double cap_tolerance = 0;    // contacts with |f_T| >= (1 - tol) mu f_N also sliding (static, sliding); 0: flags
  double iterative_tolerance = 0;  // > 0: BiCGSTAB (block Jacobi) to this relative residual instead of the direct LU
  double mu = 0;               // probes: friction during the probes (0: the checkpoint's)
  double strain = 1e-6;        // probes
};

std::string case_name(CaseKind kind, double cap_tolerance);
std::string method_text(const CaseSpec& c);    // "static" | "probe"
std::string contacts_text(const CaseSpec& c);  // frozen | sliding (static); "mu=1" | "mu=checkpoint" (probes)
// The theory's estimates are computed beside the static solve of the main cases that take the
// contact states as assumed (not the active-set iteration, not the cap-tolerance comparison).
bool estimates_case(const CaseSpec& c);
// One line saying what the case is, for the report.
std::string case_description(const CaseSpec& c);
// Drawn in the report's main figures and tables (not the cap-tolerance comparison).
bool main_case(const CaseSpec& c);
// One of the sliding-loading solves the cap-tolerance comparison sets side by side.
bool tolerance_study_case(const CaseSpec& c);
// pipeline.json's description of a case: the fields above, by name.
nlohmann::json case_json(const CaseSpec& c);

struct CaseSettings {
  double cap_tolerance = 1e-3;               // of the main sliding cases
  std::vector<double> compare_tolerances;    // extra sliding-loading solves (0 = the raw flags)
  // The sliding cases' solver: BiCGSTAB (block Jacobi) to this tolerance, 0: direct LU. Opt-in:
  // faster at small shear, but near the plateau (hundreds of sliding contacts) K is nearly
  // singular and BiCGSTAB runs to its iteration cap, far slower than the LU.
  double sliding_iterative_tolerance = 0;
  // Also solve sliding loading with the active-set iteration (case sliding_loading_consistent).
  bool consistent = false;
  bool probes = false;
  double probe_strain = 1e-6;
  double probe_tolerance = 1e-7;
  // The theory's estimates beside each estimates_case solve (none: empty).
  std::vector<stiff::EstimateKind> estimates = stiff::parse_estimate_list("all");
};

std::vector<CaseSpec> case_list(const CaseSettings& settings);

// The accuracy-against-time table of one star point (pipeline_accuracy.cpp).
struct AccuracySettings {
  std::vector<double> iterative_tolerances = {1e-4, 1e-7, 1e-10};  // BiCGSTAB (block Jacobi) rows
  bool probes = true;                                               // DEM probe rows (mu = 1)
};

// Rows against `frozen`, the frozen solve (prestress terms on) of the checkpoint at `path`: the
// affine estimate, the direct solve itself, the pair and statistical estimates and the closed
// form, iterative solves, DEM probe sets.
std::vector<stiff::AccuracyRow> accuracy_study(const std::string& path, const stiff::StaticSolveResult& frozen,
                                               const AccuracySettings& settings);

// One theoretical estimate beside a case's solve: one row of estimates.csv.
struct EstimateResult {
  stiff::TheoryEstimate estimate;
  nlohmann::json report;  // stiff::estimate_json against the case's A
};

// One row of results.csv.
struct CaseResult {
  std::uint64_t seed = 0;
  int star_index = 0;
  double gamma_over_phi0 = 0, gamma = 0, pressure = 0, q = 0;  // of the star point (checkpoint metadata)
  CaseSpec spec;
  stiff::Matrix6 A = stiff::Matrix6::Zero();
  nlohmann::json tensor;       // stiff::tensor_report_json(A)
  nlohmann::json report;       // the full solve / probe report
  std::size_t n_particles = 0, n_contacts = 0, n_active_contacts = 0, n_rattlers = 0;
  std::size_t n_flagged = 0;   // contacts flagged sliding in the checkpoint
  std::size_t n_sliding = 0;   // assumed sliding at the start of the solve (probes: at the cap)
  double n_sliding_final = 0;  // mean over the six columns after the active-set iteration
  bool converged = true;       // active set (static) / relaxation (probes)
  int solves = 1;              // factorisations (static)
  double residual = 0;
  double seconds = 0;          // wall time of this case
  double t_assembly = 0, t_factorisation = 0, t_solves = 0;  // static: phases (ordering included in factorisation)
  std::vector<EstimateResult> estimates;  // estimates_case: the theory's estimates of the same network
};

// All cases of one star point checkpoint; `frozen` (if given) receives the frozen solve with the
// prestress terms on.
std::vector<CaseResult> run_cases(const std::string& checkpoint_path, std::uint64_t seed,
                                  const std::vector<CaseSpec>& cases, const CaseSettings& settings,
                                  double* read_seconds, stiff::StaticSolveResult* frozen = nullptr);

// results.csv / results.h5 (tables documented in docs/cli.md "pipeline").
void write_results_csv(const std::string& path, const std::vector<CaseResult>& rows);
// estimates.csv: one row per seed x star point x case x estimate (docs/cli.md "pipeline").
void write_estimates_csv(const std::string& path, const std::vector<CaseResult>& rows);
void write_results_h5(const std::string& path, const std::vector<CaseResult>& rows, const nlohmann::json& run,
                      const nlohmann::json& verdicts);

// The reference study's claims decided over the K = `seeds` packings (pipeline_verdicts.cpp):
// major symmetry at mu = 1, and A1133 != A3311 beyond the scatter in sliding loading; and per star
// point whether the theory's estimates agree with the solve (and the DEM probes) qualitatively. The
// report only formats them (DIR/verdicts.json, and root attribute `verdicts` of results.h5).
nlohmann::json verdicts(const std::vector<CaseResult>& rows, const std::vector<CaseSpec>& cases, int seeds);

}  // namespace granstiff::pipeline
