// granstiff pipeline [SCENE] --out DIR [--quick] [--probes] [--seeds K] ...
// Simulate the scene for K seeds (or reuse DIR's checkpoints when they are current), analyse every
// star point (apps/pipeline_cases.cpp), collect the results (results.csv, results.h5) and write
// DIR/report.md with its figures (apps/python/pipeline_report.py, run by the Python find_python finds).
#include "apps/version.hpp"
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "apps/commands.hpp"
#include "apps/embedded_scenes.hpp"
#include "apps/pipeline.hpp"
#include "apps/python_script.hpp"
#include "libstiff/solve/stopwatch.hpp"
#include "apps/progress.hpp"
#include "libdem/io/atomic_file.hpp"
#include "libdem/io/text_file.hpp"
#include "libdem/protocol/simulation.hpp"

namespace granstiff {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using stiff::Clock;
using stiff::seconds_since;

struct PipelineArgs {
  std::string scene, out;
  bool quick = false, probes = false, fresh = false, report_only = false, no_report = false;
  int seeds = 0, threads = 0;
  double cap_tolerance = 1e-3;
  double sliding_tolerance = 0;
  std::vector<double> compare_tolerances;  // none by default: each costs as much as the sliding case
  std::string consistent = "auto";         // auto | on | off: the sliding_loading_consistent case
  int accuracy_star = -2;                  // star point of the first seed for the accuracy table (-1: none, -2: auto)
  bool accuracy_probes = true;
  std::string estimates = "all";           // the theory's estimates beside the main solves
};

// Default number of seeds per embedded scene: 2, the fewest that give a scatter.
constexpr int default_seeds_reference = 2;
constexpr int default_seeds_quick = 2;
constexpr int default_seeds_other = 1;

// --consistent auto: the active-set iteration runs for scenes of at most this many particles.
// It costs several factorisations' worth per star point (at sheared states every column may cycle
// unsettled): affordable at the quick scene's size, most of the run at the reference study's, so
// there it is opt-in.
constexpr std::int64_t consistent_auto_max_particles = 2000;

bool consistent_case(const std::string& mode, std::int64_t n_particles) {
  if (mode == "on") return true;
  if (mode == "off") return false;
  return n_particles <= consistent_auto_max_particles;
}

// The scene text with [scene] seed = `seed` (the value replaced in place, comments kept; the
// line added after [scene] when the scene has none).
std::string with_seed(const std::string& text, std::uint64_t seed) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line, table;
  bool done = false;
  const std::regex table_re(R"(^\s*\[+\s*([A-Za-z_]+)\s*\]+)"), seed_re(R"(^(\s*seed\s*=\s*)([0-9]+)(.*)$)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, table_re)) {
      if (table == "scene" && !done) {  // leaving [scene] without a seed line: add one
        out << "seed = " << seed << "\n";
        done = true;
      }
      table = m[1];
    } else if (table == "scene" && !done && std::regex_match(line, m, seed_re)) {
      out << m[1] << seed << m[3] << "\n";
      done = true;
      continue;
    }
    out << line << "\n";
  }
  if (!done) throw std::runtime_error("pipeline: the scene has no [scene] table to set the seed in");
  return out.str();
}

const dem::TriaxialStage* triaxial_stage(const dem::Scene& scene) {
  const dem::TriaxialStage* t = nullptr;
  for (const auto& s : scene.stages)
    if (const auto* x = std::get_if<dem::TriaxialStage>(&s)) t = x;
  return t;
}

fs::path star_path(const fs::path& dir, const dem::TriaxialStage& t, std::size_t k) {
  return dir / (t.checkpoint + "-" + std::to_string(k) + ".h5");
}

bool all_star_points(const fs::path& dir, const dem::TriaxialStage& t) {
  for (std::size_t k = 0; k < t.star_points.size(); ++k)
    if (!fs::exists(star_path(dir, t, k))) return false;
  return fs::exists(dir / "history.h5");
}

// The first star checkpoint in `dir` written by another scene than `text` (its own
// /parameters/scene, not only scene.toml: an interrupted run of another scene leaves its own), or "".
std::string star_of_another_scene(const fs::path& dir, const dem::TriaxialStage& t, const std::string& text) {
  for (std::size_t k = 0; k < t.star_points.size(); ++k)
    if (const fs::path p = star_path(dir, t, k); fs::exists(p) && dem::read_checkpoint_scene(p.string()) != text)
      return p.string();
  return "";
}

void run_report_script(const fs::path& dir, const std::string& python) {
  const fs::path script = script_next_to_binary("granstiff_pipeline_report.py", "pipeline");
  if (const int status = run_python(python, script, {dir.string()}, "pipeline"); status != 0)
    throw std::runtime_error("pipeline: the report script " + script.string() + " failed (exit status " +
                             std::to_string(status) + ", run by " + python + ")");
}

void write_json(const fs::path& p, const json& j) {
  dem::write_text_atomically(p.string(), [&](std::ostream& out) { out << j.dump(2) << "\n"; });
}

void run(const PipelineArgs& a) {
  const auto t_start = Clock::now();
  if (a.quick && !a.scene.empty()) throw std::runtime_error("pipeline: give a SCENE or --quick, not both");
  // The scene: a file, or one of the embedded ones.
  std::string text, path;
  if (!a.scene.empty()) {
    if (!fs::is_regular_file(a.scene)) throw std::runtime_error("pipeline: scene " + a.scene + ": no such file");
    text = dem::read_text(a.scene);
    path = a.scene;
  } else if (a.quick) {
    text = embedded::quick_scene;
    path = embedded::quick_scene_path;
  } else {
    text = embedded::reference_scene;
    path = embedded::reference_scene_path;
  }
  const dem::Scene base = dem::parse_scene(text, path);
  const dem::TriaxialStage* tri = triaxial_stage(base);
  if (!tri || tri->star_points.empty())
    throw std::runtime_error("pipeline: scene " + path + " has no triaxial stage with star points: nothing to analyse");
  const int seeds = a.seeds > 0 ? a.seeds
                    : a.scene.empty() ? (a.quick ? default_seeds_quick : default_seeds_reference)
                                      : default_seeds_other;
  const int threads = a.threads > 0 ? a.threads : base.threads;
  if (threads > 0) omp_set_num_threads(threads);

  const fs::path dir(a.out);
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw std::runtime_error("pipeline: --out " + a.out + " exists and is not a directory");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("pipeline: --out " + a.out + ": cannot create the directory (" + ec.message() + ")");

  // Found before the long part, so that a missing matplotlib is said at once.
  const std::string python = a.no_report && !a.report_only ? "" : find_python("pipeline");
  if (a.report_only) {
    if (!fs::exists(dir / "results.csv") || !fs::exists(dir / "pipeline.json"))
      throw std::runtime_error("pipeline: --report-only: " + a.out + " has no results.csv / pipeline.json yet");
    run_report_script(dir, python);
    std::printf("report: %s\n", (dir / "report.md").c_str());
    return;
  }

  // auto: the second star point (the first sheared one in the embedded scenes), or the only one.
  const int n_stars = static_cast<int>(tri->star_points.size());
  const int accuracy_star = a.accuracy_star == -2 ? std::min(1, n_stars - 1) : a.accuracy_star;
  if (accuracy_star >= n_stars)
    throw std::runtime_error("pipeline: --accuracy-star " + std::to_string(a.accuracy_star) + ": the scene has " +
                             std::to_string(n_stars) + " star points (0 to " + std::to_string(n_stars - 1) + ")");

  pipeline::CaseSettings settings;
  settings.cap_tolerance = a.cap_tolerance;
  settings.compare_tolerances = a.compare_tolerances;
  settings.sliding_iterative_tolerance = a.sliding_tolerance;
  settings.consistent = consistent_case(a.consistent, base.count);
  settings.probes = a.probes;
  settings.estimates = stiff::parse_estimate_list(a.estimates);
  const auto cases = pipeline::case_list(settings);

  json run_info = {{"scene_name", base.name},
                   {"scene_path", path},
                   {"embedded", a.scene.empty()},
                   {"n_particles", base.count},
                   {"diameter", base.diameter},
                   {"material", {{"shear_modulus", base.material.shear_modulus},
                                 {"poisson", base.material.poisson},
                                 {"density", base.material.density}}},
                   {"friction", tri->friction},
                   {"pressure", tri->pressure},
                   {"phi0", tri->phi0},
                   {"star_points", tri->star_points},
                   {"version", GRANSTIFF_VERSION_STRING},
                   {"threads", omp_get_max_threads()},
                   {"cap_tolerance", a.cap_tolerance},
                   {"sliding_iterative_tolerance", a.sliding_tolerance},
                   {"compare_tolerances", a.compare_tolerances},
                   {"consistent", {{"mode", a.consistent}, {"runs", settings.consistent},
                                   {"auto_max_particles", consistent_auto_max_particles}}},
                   {"probes", a.probes},
                   {"estimates", json::array()},
                   {"seeds", json::array()}};
  for (const auto k : settings.estimates) run_info["estimates"].push_back(stiff::to_string(k));
  run_info["cases"] = json::array();
  for (const auto& c : cases) run_info["cases"].push_back(pipeline::case_json(c));

  std::vector<pipeline::CaseResult> rows;
  std::vector<stiff::AccuracyRow> accuracy_table;
  for (int i = 0; i < seeds; ++i) {
    const std::uint64_t seed = base.seed + static_cast<std::uint64_t>(i);
    const std::string seed_text = seed == base.seed ? text : with_seed(text, seed);
    const dem::Scene scene = dem::parse_scene(seed_text, path);
    const fs::path sdir = dir / ("seed-" + std::to_string(seed));
    json sj = {{"seed", seed}, {"dir", sdir.filename().string()}};
    // Reuse, resume, or simulate.
    const bool same_scene = fs::exists(sdir / "scene.toml") && dem::read_text((sdir / "scene.toml").string()) == seed_text;
    const std::string foreign_star = same_scene ? star_of_another_scene(sdir, *tri, seed_text) : "";
    if ((fs::exists(sdir / "scene.toml") && !same_scene) || !foreign_star.empty()) {
      if (!a.fresh)
        throw std::runtime_error("pipeline: " + (foreign_star.empty() ? (sdir / "scene.toml").string() : foreign_star) +
                                 " is another scene than " + path + " (seed " + std::to_string(seed) +
                                 (foreign_star.empty() ? "" : "; its /parameters/scene") +
                                 "): choose another --out, or pass --fresh to simulate anew into it");
      for (const auto& e : fs::directory_iterator(sdir))
        if (e.path().extension() == ".h5") fs::remove(e.path());
    }
    const bool reusable = same_scene && foreign_star.empty();
    if (reusable && all_star_points(sdir, *tri)) {
      std::printf("seed %llu: reusing the checkpoints in %s (scene unchanged, all %zu star points present): not "
                  "simulating\n", static_cast<unsigned long long>(seed), sdir.c_str(), tri->star_points.size());
      sj["simulation"] = "reused";
      sj["simulate_seconds"] = 0.0;
    } else {
      dem::SimulationOptions options;
      options.resume = reusable && fs::exists(sdir / "restart.h5");
      options.force = a.fresh;  // the folder's other run (its .h5 files removed above) is replaced
      std::printf("seed %llu: %s %s into %s\n", static_cast<unsigned long long>(seed),
                  options.resume ? "resuming the interrupted simulation of" : "simulating", path.c_str(), sdir.c_str());
      std::fflush(stdout);
      ProgressBar bar;
      options.progress = [&bar](double f, const std::string& s) { bar.update(f, s); };
      const dem::SimulationResult r = dem::simulate(scene, sdir.string(), options);
      bar.finish();
      if (!all_star_points(sdir, *tri))
        throw std::runtime_error("pipeline: " + sdir.string() + ": the simulation ended without all star points "
                                 "(pass --fresh to simulate anew)");
      std::printf("seed %llu: %lld steps in %.1f s\n", static_cast<unsigned long long>(seed),
                  static_cast<long long>(r.steps), r.seconds);
      sj["simulation"] = options.resume ? "resumed" : "simulated";
      sj["simulate_seconds"] = r.seconds;
      sj["steps"] = r.steps;
    }
    const auto t_analyse = Clock::now();
    double read_total = 0;
    for (std::size_t k = 0; k < tri->star_points.size(); ++k) {
      double read_seconds = 0;
      const std::string star_file = star_path(sdir, *tri, k).string();
      const bool accuracy_here = i == 0 && static_cast<int>(k) == accuracy_star;
      stiff::StaticSolveResult frozen;
      auto star_rows = pipeline::run_cases(star_file, seed, cases, settings, &read_seconds,
                                           accuracy_here ? &frozen : nullptr);
      read_total += read_seconds;
      const double gamma_over_phi0 = star_rows.front().gamma_over_phi0;
      std::printf("seed %llu star %zu (gamma/Phi0 = %.3g):", static_cast<unsigned long long>(seed), k, gamma_over_phi0);
      for (const auto& r : star_rows) std::printf(" %s %.2fs", r.spec.name.c_str(), r.seconds);
      std::printf("\n");
      std::fflush(stdout);
      for (auto& r : star_rows) rows.push_back(std::move(r));
      if (accuracy_here) {
        // Optional: a failure here is reported and the run goes on (its results are written at the end).
        const auto t0 = Clock::now();
        pipeline::AccuracySettings acc;
        acc.probes = a.accuracy_probes;
        json info = {{"seed", seed}, {"star_index", k}, {"checkpoint", fs::relative(star_file, dir).string()},
                     {"gamma_over_phi0", gamma_over_phi0}, {"csv", "accuracy.csv"}};
        try {
          accuracy_table = pipeline::accuracy_study(star_file, frozen, acc);
        } catch (const std::exception& e) {
          info["error"] = e.what();
          std::fprintf(stderr, "granstiff: warning: pipeline: the accuracy table at %s failed: %s\n", star_file.c_str(),
                       e.what());
        }
        const double seconds = seconds_since(t0);
        info["seconds"] = seconds;
        run_info["accuracy"] = info;
        std::printf("seed %llu star %zu: accuracy against time, %zu rows in %.1f s\n",
                    static_cast<unsigned long long>(seed), k, accuracy_table.size(), seconds);
        std::fflush(stdout);
      }
    }
    sj["read_seconds"] = read_total;
    sj["analyse_seconds"] = seconds_since(t_analyse);
    run_info["seeds"].push_back(sj);
  }
  run_info["total_seconds_before_report"] = seconds_since(t_start);
  const json verdicts = pipeline::verdicts(rows, cases, seeds);
  pipeline::write_results_csv((dir / "results.csv").string(), rows);
  pipeline::write_estimates_csv((dir / "estimates.csv").string(), rows);
  pipeline::write_results_h5((dir / "results.h5").string(), rows, run_info, verdicts);
  write_json(dir / "verdicts.json", verdicts);
  // Written with the other results, so that accuracy.csv always belongs to pipeline.json's run.
  const fs::path accuracy_csv = dir / "accuracy.csv";
  if (!accuracy_table.empty()) {
    dem::write_file_atomically(accuracy_csv.string(),
                               [&](const std::string& tmp) { stiff::write_accuracy_csv(tmp, accuracy_table); });
  } else {
    fs::remove(accuracy_csv);
  }
  write_json(dir / "pipeline.json", run_info);
  if (!a.no_report) run_report_script(dir, python);
  std::printf("results: %s, %s (%zu rows)\n", (dir / "results.csv").c_str(), (dir / "results.h5").c_str(), rows.size());
  if (!a.no_report) std::printf("report: %s\n", (dir / "report.md").c_str());
  std::printf("pipeline: %.1f s\n", seconds_since(t_start));
}

}  // namespace

void register_pipeline(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "pipeline",
      "Simulate a scene for one or more seeds (or reuse DIR's current checkpoints), analyse every star point "
      "(static solves: frozen = mu 1 with prestress terms on and off, sliding loading with the contacts at the cap "
      "kept sliding and (--consistent) with the active-set iteration, sliding unloading, sliding loading at other "
      "cap tolerances; DEM probes with --probes), collect "
      "DIR/results.csv and DIR/results.h5 and write DIR/report.md with its figures. Without SCENE: the embedded "
      "reference study (10,000 spheres); --quick: the embedded quick scene (1,000). docs/cli.md.");
  auto a = std::make_shared<PipelineArgs>();
  cmd->add_option("scene", a->scene, "Scene file (TOML) with a triaxial stage (default: the embedded reference study)");
  cmd->add_option("--out", a->out, "Output directory: DIR/seed-<s>/ per packing, results.*, report.md, figures/")
      ->required();
  cmd->add_flag("--quick", a->quick, "Run the embedded quick scene (1,000 spheres) instead of the reference study");
  cmd->add_flag("--probes", a->probes, "Also run the DEM probes (mu = 1 and the scene's mu, loading, strain 1e-6)");
  cmd->add_option("--seeds", a->seeds,
                  "Independent packings: seeds s, s+1, ... (default: 2 for the reference study and for --quick, "
                  "1 for a scene file)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--cap-tolerance", a->cap_tolerance,
                  "Sliding cases: contacts with |f_T| >= (1 - TOL) mu f_N count as sliding, besides the DEM's flags "
                  "(default 1e-3; 0: the flags only)")
      ->check(CLI::Range(0.0, 0.5));
  cmd->add_option("--sliding-tolerance", a->sliding_tolerance,
                  "Sliding cases: BiCGSTAB (block Jacobi) to this relative residual, e.g. 1e-10 (A to ~1e-11 of UMFPACK, "
                  "2x faster at small shear, far slower near the plateau where K is nearly singular); default 0: direct LU (MUMPS)")
      ->check(CLI::Range(0.0, 1e-2));
  cmd->add_option("--compare-tolerances", a->compare_tolerances,
                  "Extra sliding-loading solves at these cap tolerances, comma-separated (0: the DEM's flags only; default none)")
      ->delimiter(',');
  cmd->add_option("--consistent", a->consistent,
                  "Also solve sliding loading with the active-set iteration per strain column "
                  "(case sliding_loading_consistent): on, off, or auto = on for scenes of at most " +
                      std::to_string(consistent_auto_max_particles) +
                      " particles (default auto: on for --quick, off for the reference study, where it costs "
                      "minutes per star point)")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  cmd->add_option("--accuracy-star", a->accuracy_star,
                  "Star point (of the first seed) where the report's accuracy-against-time table is measured: "
                  "affine, direct, BiCGSTAB at 1e-4/1e-7/1e-10, DEM probe sets at mu = 1 (default 1, the second "
                  "star point, or 0 if the scene has only one; -1: none)")
      ->check(CLI::Range(-1, 1000000));
  cmd->add_flag("!--no-accuracy-probes", a->accuracy_probes, "Leave the DEM probe rows out of the accuracy table");
  cmd->add_option("--estimates", a->estimates,
                  "The theory's estimates beside the frozen, sliding loading and unloading solves, comma-separated: "
                  "affine, pair, statistical, closed_form; all (default) or none (docs/theory.md)");
  cmd->add_flag("--fresh", a->fresh, "Simulate anew into a DIR that holds another scene's run");
  cmd->add_flag("--report-only", a->report_only, "Only rewrite report.md and the figures from DIR's results");
  cmd->add_flag("--no-report", a->no_report, "Stop after results.csv / results.h5 (no Python)");
  cmd->add_option("--threads", a->threads, "OpenMP threads (default: the scene's, else all cores)");
  cmd->callback([a] { run(*a); });
}

}  // namespace granstiff
