// bench_dem_throughput: time steps of our DEM engine on a dense packing, beside LAMMPS on the
// very same packing, and print microseconds per particle-step (median of repeats) with ratios.
//
//   bench_dem_throughput [CHECKPOINT] [--steps N] [--repeats R] [--markdown FILE] ...
//
// Without CHECKPOINT it makes its own packing by running data/scenes/quick.toml (1,000 spheres).
// Our engine runs with mu from the checkpoint (0.4 in the reference) and frictionless, on 1 and 2
// OpenMP threads; LAMMPS (pair granular hertz/material + mindlin, and gran/hertz/history) on 1
// and 2 MPI ranks, from the input scripts in bench/lammps/. Both start from the same positions at
// rest with plain velocity Verlet, dt fixed, skin 0.1 D, and print the contact-virial pressure,
// so the table shows the two codes simulated the same packing.
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/lammps_io.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libdem/parallel/cpu_use.hpp"
#include "libdem/engine/engine.hpp"
#include "libdem/engine/observables.hpp"
#include "libdem/protocol/scene.hpp"
#include "libdem/protocol/stages.hpp"

namespace fs = std::filesystem;

namespace {

using bench::find_on_path;
using bench::shell_quote;

struct Options {
  std::string checkpoint;
  std::int64_t steps = 2000;
  int repeats = 3;
  std::string markdown;
  std::string lammps;           // binary; "" = look for lmp, lmp_mpi, lmp_serial on PATH
  bool no_lammps = false;
  bool no_gran_hertz_history = false;
  std::string mpirun = "mpirun --allow-run-as-root";
  std::vector<int> threads = {1, 2};
  std::string workdir;          // LAMMPS files; "" = a fresh folder under the temp dir
  std::string lammps_inputs = GRANSTIFF_SOURCE_DIR "/bench/lammps";
  std::string write_packing;    // save the packing (useful with the scene-built one)
};

struct Row {
  std::string code, model;
  int parallel = 1;             // threads or ranks
  std::string parallel_kind;    // "threads" / "ranks"
  std::vector<double> us_per_particle_step;  // one per repeat
  std::vector<double> cpu_use;  // CPU time / (wall time * threads or ranks), %, one per repeat
  std::int64_t rebuilds = -1;   // neighbour-list builds during the timed steps (last repeat)
  double p_start = NAN, p_end = NAN;  // contact-virial pressure, Pa
  double z_start = NAN;               // contacts per particle (2 Nc / N)
  dem::StepPhases phases;             // ours: where the step's time went, summed over repeats
  double skipped_packs_per_step = NAN, packs = NAN;  // ours: idle packs skipped (last repeat), packs of 8 pairs
  double median() const {
    std::vector<double> v = us_per_particle_step;
    std::sort(v.begin(), v.end());
    return v.empty() ? NAN : v[v.size() / 2];
  }
  // CPU time per particle-step (wall time x CPU use): on a loaded machine, where a descheduled
  // process's wall time counts time it did not run, the steadier figure of the two.
  double median_cpu_us() const {
    std::vector<double> v;
    for (std::size_t r = 0; r < us_per_particle_step.size() && r < cpu_use.size(); ++r)
      v.push_back(us_per_particle_step[r] * cpu_use[r] / 100.0);
    std::sort(v.begin(), v.end());
    return v.empty() ? NAN : v[v.size() / 2];
  }
  double median_cpu_use() const {
    std::vector<double> v = cpu_use;
    std::sort(v.begin(), v.end());
    return v.empty() ? NAN : v[v.size() / 2];
  }
};

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (!(f >> a >> b >> c)) return "unknown";
  return a + " " + b + " " + c;
}

double mean_diameter(const dem::State& s) {
  double d = 0;
  for (double r : s.particles.radius) d += 2.0 * r;
  return s.particles.size() ? d / static_cast<double>(s.particles.size()) : 0.0;
}

// ---------------------------------------------------------------------------------------------
// The packing

struct Packing {
  dem::State state;
  dem::Material material;
  std::string source;
};

Packing load_packing(const Options& opt) {
  if (!opt.checkpoint.empty()) {
    dem::Checkpoint c = dem::read_checkpoint(opt.checkpoint);
    return {std::move(c.state), c.meta.material, opt.checkpoint + " (" + c.meta.label + ")"};
  }
  const std::string scene_path = GRANSTIFF_SOURCE_DIR "/data/scenes/quick.toml";
  std::cout << "No checkpoint given: building a packing with " << scene_path << " ..." << std::flush;
  const auto t0 = std::chrono::steady_clock::now();
  const dem::Scene scene = dem::read_scene(scene_path);
  if (scene.threads > 0) omp_set_num_threads(scene.threads);
  dem::Engine engine = dem::make_engine(scene, dem::generate_gas(scene));
  dem::run_scene(scene, engine, {});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << " done in " << std::fixed << std::setprecision(1) << s << " s ("
            << engine.state().step << " steps)\n" << std::defaultfloat;
  return {engine.state(), scene.material, scene_path + " (built)"};
}

// ---------------------------------------------------------------------------------------------
// Our engine

dem::EngineSettings bench_settings(const Packing& packing) {
  dem::EngineSettings settings;
  settings.material = packing.material;
  settings.time_step_safety = 0.2;
  settings.skin = 0.1 * mean_diameter(packing.state);
  settings.relaxation = dem::Relaxation::local_damping;
  settings.damping = 0.0;  // plain velocity Verlet, as LAMMPS fix nve/sphere
  settings.fixed_time_step = 2e-8;
  settings.time_phases = true;  // six clock reads a step: the breakdown printed below the table
  return settings;
}

Row ours_row(double mu, int threads) {
  Row row;
  row.code = "granstiff";
  std::ostringstream m;
  if (mu > 0) m << "Hertz-Mindlin, mu = " << mu;
  else m << "Hertz, frictionless (mu = 0)";
  row.model = m.str();
  row.parallel = threads;
  row.parallel_kind = "threads";
  return row;
}

// One timed run of our engine: a fresh engine on a copy of the packing, at rest.
void time_ours_once(const Packing& packing, double mu, int threads, const Options& opt, Row& row) {
  omp_set_num_threads(threads);
  dem::ServoTargets servo;  // the cell held still
  servo.stress_controlled = {false, false, false};
  servo.strain_rate = dem::Vec3::Zero();

  dem::State state = packing.state;
  for (auto& v : state.particles.velocity) v.setZero();  // at rest, as the LAMMPS data file
  for (auto& w : state.particles.angular_velocity) w.setZero();
  // A neighbour list of our own build, as LAMMPS builds its own at setup (the checkpoint's may
  // come from an older build_pairs; the tangential history moves over to it).
  state.pairs.position_at_build.clear();
  dem::Engine engine(bench_settings(packing), std::move(state));
  engine.set_friction(mu);
  engine.initialise_forces();
  const bool first = row.us_per_particle_step.empty();
  if (first) {
    const dem::Observables o = dem::measure(engine.state());
    row.p_start = o.pressure;
    row.z_start = o.coordination;
  }
  const std::int64_t rebuilds0 = engine.rebuilds();
  const double cpu0 = dem::process_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t k = 0; k < opt.steps; ++k) engine.step(servo);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  row.cpu_use.push_back(100.0 * (dem::process_cpu_seconds() - cpu0) / (s * threads));
  row.us_per_particle_step.push_back(
      1e6 * s / (static_cast<double>(opt.steps) * static_cast<double>(engine.state().particles.size())));
  row.rebuilds = engine.rebuilds() - rebuilds0;
  row.phases += engine.phases();
  row.skipped_packs_per_step = static_cast<double>(engine.skipped_packs()) / static_cast<double>(opt.steps);
  row.packs = static_cast<double>(engine.state_without_pair_forces().pairs.size()) / 8.0;
  if (first) row.p_end = dem::measure(engine.state()).pressure;
}

// ---------------------------------------------------------------------------------------------
// LAMMPS

// The packing as a LAMMPS data file (bench/lammps_io.hpp).
void write_lammps_data(const Packing& packing, const fs::path& path) {
  bench::write_lammps_data(packing.state, packing.source, path);
}

struct LammpsRun {
  bool ok = false;
  double loop_seconds = NAN;
  double cpu_use = NAN;  // LAMMPS's "% CPU use"
  int procs = 0;
  std::int64_t steps = 0, atoms = 0, neighbour_builds = -1;
  double p_start = NAN, p_end = NAN, contacts2_start = NAN;
  std::string error;
};

LammpsRun parse_lammps_log(const fs::path& log) {
  LammpsRun run;
  std::ifstream f(log);
  if (!f) {
    run.error = "no log " + log.string();
    return run;
  }
  const std::regex loop(R"(Loop time of ([0-9.eE+-]+) on ([0-9]+) procs for ([0-9]+) steps with ([0-9]+) atoms)");
  const std::regex cpu(R"(([0-9.]+)% CPU use with)");
  const std::regex builds(R"(Neighbor list builds\s*=\s*([0-9]+))");
  const std::regex header(R"(^\s*Step\s+c_pv\s+c_nc\s*$)");
  std::string line;
  bool in_thermo = false;
  std::vector<std::array<double, 3>> rows;
  std::smatch m;
  while (std::getline(f, line)) {
    if (std::regex_search(line, m, loop)) {
      run.loop_seconds = std::stod(m[1]);
      run.procs = std::stoi(m[2]);
      run.steps = std::stoll(m[3]);
      run.atoms = std::stoll(m[4]);
      in_thermo = false;
    } else if (std::regex_search(line, m, cpu)) {
      run.cpu_use = std::stod(m[1]);
    } else if (std::regex_search(line, m, builds)) {
      run.neighbour_builds = std::stoll(m[1]);
    } else if (std::regex_search(line, header)) {
      in_thermo = true;
    } else if (in_thermo) {
      std::istringstream ls(line);
      std::array<double, 3> v{};
      if (ls >> v[0] >> v[1] >> v[2]) rows.push_back(v);
    } else if (line.rfind("ERROR", 0) == 0 && run.error.empty()) {
      run.error = line;
    }
  }
  if (rows.size() >= 1) {
    run.p_start = rows.front()[1];
    run.contacts2_start = rows.front()[2];
    run.p_end = rows.back()[1];
  }
  run.ok = std::isfinite(run.loop_seconds) && run.atoms > 0 && run.steps > 0;
  if (!run.ok && run.error.empty()) run.error = "no \"Loop time\" line in " + log.string();
  return run;
}

struct LammpsStyle {
  std::string input;  // file in bench/lammps/
  std::string model;
  std::string vars;   // -var arguments beyond data/skin/dt/steps
};

Row lammps_row(const LammpsStyle& style, int ranks) {
  Row row;
  row.code = "LAMMPS";
  row.model = style.model;
  row.parallel = ranks;
  row.parallel_kind = "ranks";
  return row;
}

// One timed LAMMPS run; false (with the reason on stderr) if it failed.
bool time_lammps_once(const std::string& lmp, const LammpsStyle& style, int ranks, const fs::path& workdir,
                      const fs::path& data, double skin, const Options& opt, std::size_t n_particles,
                      Row& row) {
  const fs::path input = fs::path(opt.lammps_inputs) / style.input;
  std::ostringstream skin_s, dt_s;
  skin_s << std::setprecision(17) << skin;
  dt_s << std::setprecision(17) << 2e-8;
  const std::string stem = fs::path(style.input).stem().string() + "-np" + std::to_string(ranks) + "-" +
                           std::to_string(row.us_per_particle_step.size());
  const fs::path log = workdir / (stem + ".log"), out = workdir / (stem + ".out");
  std::ostringstream cmd;
  cmd << "cd " << shell_quote(workdir.string()) << " && OMP_NUM_THREADS=1 ";
  if (ranks > 1) cmd << opt.mpirun << " -np " << ranks << ' ';
  cmd << shell_quote(lmp) << " -nocite -screen none -log " << shell_quote(log.string()) << " -in "
      << shell_quote(input.string()) << " -var data " << shell_quote(data.string()) << " -var skin "
      << skin_s.str() << " -var dt " << dt_s.str() << " -var steps " << opt.steps << ' ' << style.vars
      << " > " << shell_quote(out.string()) << " 2>&1";
  std::error_code ec;
  fs::remove(log, ec);  // never parse a stale log
  const int status = std::system(cmd.str().c_str());
  const LammpsRun run = parse_lammps_log(log);
  if (status != 0 || !run.ok) {
    std::cerr << "\nLAMMPS " << style.model << " on " << ranks << " ranks failed (exit status " << status
              << "): " << run.error << "\n  command: " << cmd.str() << "\n  see " << log.string() << " and "
              << out.string() << '\n';
    return false;
  }
  if (run.procs != ranks || static_cast<std::size_t>(run.atoms) != n_particles || run.steps != opt.steps) {
    std::cerr << "\nLAMMPS ran " << run.atoms << " atoms on " << run.procs << " procs for " << run.steps
              << " steps; expected " << n_particles << " on " << ranks << " for " << opt.steps << '\n';
    return false;
  }
  if (row.us_per_particle_step.empty()) {
    row.p_start = run.p_start;
    row.p_end = run.p_end;
    row.z_start = run.contacts2_start / static_cast<double>(run.atoms);
  }
  row.us_per_particle_step.push_back(1e6 * run.loop_seconds /
                                     (static_cast<double>(run.steps) * static_cast<double>(run.atoms)));
  row.cpu_use.push_back(run.cpu_use);
  row.rebuilds = run.neighbour_builds;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Output

std::string fmt(double v, int precision, bool fixed = true) {
  if (!std::isfinite(v)) return "—";
  std::ostringstream s;
  if (fixed) s << std::fixed;
  s << std::setprecision(precision) << v;
  return s.str();
}

std::string fmt_rate(double per_s) {
  if (!std::isfinite(per_s)) return "—";
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << per_s / 1e6 << " M";
  return s.str();
}

const Row* find(const std::vector<Row>& rows, const std::string& code, const std::string& model_prefix,
                int parallel) {
  for (const Row& r : rows)
    if (r.code == code && r.model.rfind(model_prefix, 0) == 0 && r.parallel == parallel) return &r;
  return nullptr;
}

struct Report {
  std::vector<std::string> header_lines;
  std::vector<Row> rows;
  std::vector<std::string> ratio_lines;
};

void print_text(const Report& rep, std::ostream& o) {
  o << '\n';
  for (const auto& l : rep.header_lines) o << l << '\n';
  o << '\n';
  const char* head[] = {"code", "model", "par.", "us/particle-step", "(min..max)", "particle-steps/s",
                        "CPU use", "CPU us/p-step", "rebuilds", "p start kPa", "p end kPa", "Z start"};
  std::vector<std::vector<std::string>> cells;
  cells.push_back(std::vector<std::string>(std::begin(head), std::end(head)));
  for (const Row& r : rep.rows) {
    auto mm = std::minmax_element(r.us_per_particle_step.begin(), r.us_per_particle_step.end());
    cells.push_back({r.code, r.model, std::to_string(r.parallel) + " " + r.parallel_kind, fmt(r.median(), 4),
                     fmt(*mm.first, 3) + ".." + fmt(*mm.second, 3), fmt_rate(1e6 / r.median()),
                     fmt(r.median_cpu_use(), 0) + " %", fmt(r.median_cpu_us(), 4), std::to_string(r.rebuilds),
                     fmt(r.p_start / 1e3, 2),
                     fmt(r.p_end / 1e3, 2),
                     fmt(r.z_start, 3)});
  }
  std::vector<std::size_t> width(cells[0].size(), 0);
  for (const auto& row : cells)
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (std::size_t c = 0; c < cells[i].size(); ++c)
      o << (c ? "  " : "") << std::left << std::setw(static_cast<int>(width[c])) << cells[i][c];
    o << '\n';
    if (i == 0) {
      for (std::size_t c = 0; c < width.size(); ++c) o << (c ? "  " : "") << std::string(width[c], '-');
      o << '\n';
    }
  }
  o << std::right << '\n';
  for (const auto& l : rep.ratio_lines) o << l << '\n';
}

void write_markdown(const Report& rep, const std::string& path) {
  std::ofstream o(path);
  o << "# DEM throughput\n\n";
  for (const auto& l : rep.header_lines) o << "- " << l << '\n';
  o << "\n| code | model | threads/ranks | µs per particle-step (median) | min..max | particle-steps/s | "
       "CPU use | CPU µs per particle-step | rebuilds | p start (kPa) | p end (kPa) | Z start |\n";
  o << "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const Row& r : rep.rows) {
    auto mm = std::minmax_element(r.us_per_particle_step.begin(), r.us_per_particle_step.end());
    o << "| " << r.code << " | " << r.model << " | " << r.parallel << ' ' << r.parallel_kind << " | "
      << fmt(r.median(), 4) << " | " << fmt(*mm.first, 3) << ".." << fmt(*mm.second, 3) << " | "
      << fmt_rate(1e6 / r.median()) << " | " << fmt(r.median_cpu_use(), 0) << " % | " << fmt(r.median_cpu_us(), 4) << " | " << r.rebuilds << " | "
      << fmt(r.p_start / 1e3, 2) << " | " << fmt(r.p_end / 1e3, 2) << " | " << fmt(r.z_start, 3) << " |\n";
  }
  o << '\n';
  for (const auto& l : rep.ratio_lines) o << "- " << l << '\n';
  if (!o) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{"DEM throughput: our engine vs LAMMPS on one dense packing (us per particle-step)"};
  app.add_option("checkpoint", opt.checkpoint,
                 "dense packing (HDF5 checkpoint); default: build one with data/scenes/quick.toml")
      ->check(CLI::ExistingFile);
  app.add_option("--steps", opt.steps, "timed steps per run")->check(CLI::PositiveNumber);
  app.add_option("--repeats", opt.repeats, "runs per configuration (the median is reported)")
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", opt.threads, "thread / rank counts to run")->delimiter(',');
  app.add_option("--markdown", opt.markdown, "also write the table as Markdown to this file");
  app.add_option("--lammps", opt.lammps, "LAMMPS binary (default: lmp, lmp_mpi or lmp_serial on PATH)");
  app.add_flag("--no-lammps", opt.no_lammps, "time our engine only");
  app.add_flag("--no-gran-hertz-history", opt.no_gran_hertz_history,
               "skip the pair_style gran/hertz/history variant");
  app.add_option("--mpirun", opt.mpirun, "MPI launcher for more than one rank");
  app.add_option("--workdir", opt.workdir, "folder for the LAMMPS data, logs (default: a new temp folder)");
  app.add_option("--lammps-inputs", opt.lammps_inputs, "folder of granular.in, gran_hertz_history.in");
  app.add_option("--write-packing", opt.write_packing, "save the packing used as a checkpoint");
  CLI11_PARSE(app, argc, argv);

  try {
    const std::string load0 = load_average();
    Packing packing = load_packing(opt);
    const dem::State& s0 = packing.state;
    const std::size_t n = s0.particles.size();
    const double mu = s0.friction > 0 ? s0.friction : 0.4;
    const double diameter = mean_diameter(s0);
    const double skin = 0.1 * diameter;
    const dem::Observables obs = dem::measure(s0);
    if (!opt.write_packing.empty()) {
      dem::CheckpointMeta meta;
      meta.label = "bench-packing";
      meta.material = packing.material;
      if (const fs::path dir = fs::path(opt.write_packing).parent_path(); !dir.empty()) fs::create_directories(dir);
      dem::write_checkpoint(opt.write_packing, s0, obs, meta);
      std::cout << "Packing written to " << opt.write_packing << '\n';
    }

    Report rep;
    {
      std::ostringstream h;
      h << "packing: " << packing.source << ": " << n << " spheres, D = " << diameter * 1e3
        << " mm, phi = " << std::setprecision(4) << obs.solid_fraction << ", p = " << obs.pressure / 1e3
        << " kPa, Z = " << obs.coordination << ", mu = " << mu;
      rep.header_lines.push_back(h.str());
    }
    {
      const dem::Material& m = packing.material;
      std::ostringstream h;
      h << "material: G = " << m.shear_modulus / 1e9 << " GPa, nu = " << m.poisson
        << ", E = " << m.young() / 1e9 << " GPa, rho = " << m.density << " kg/m^3";
      rep.header_lines.push_back(h.str());
    }
    {
      std::ostringstream h;
      h << "runs: " << opt.steps << " steps of dt = 2e-8 s from rest, no damping, skin = 0.1 D = "
        << skin * 1e6 << " um, cell held still; median of " << opt.repeats
        << " repeats; loop time only (LAMMPS \"Loop time\", ours around the step loop)";
      rep.header_lines.push_back(h.str());
    }
    {
      std::ostringstream h;
      h << "p start/end: contact-virial pressure at the first and last step (ours: dem::measure; "
           "LAMMPS: compute pressure NULL virial); Z: contacts per particle; rebuilds: neighbour-list "
           "builds in the timed steps; CPU use: CPU time / (wall time x threads or ranks), below 100 % "
           "when other work shares the cores; CPU us/p-step: wall time x CPU use, the steadier figure "
           "on a loaded machine";
      rep.header_lines.push_back(h.str());
    }

    // The configurations; each repeat runs them all in turn (round-robin), so a burst of load
    // from other work on the machine falls on every row alike rather than on one.
    struct Job {
      Row row;
      std::function<bool(Row&)> run;
      bool failed = false;
    };
    std::vector<Job> jobs;
    for (double m : {mu, 0.0})
      for (int t : opt.threads)
        jobs.push_back({ours_row(m, t), [&packing, &opt, m, t](Row& r) {
                          time_ours_once(packing, m, t, opt, r);
                          return true;
                        }});

    std::string lmp;
    if (!opt.no_lammps) {
      if (!opt.lammps.empty()) lmp = find_on_path(opt.lammps);
      else
        for (const char* name : {"lmp", "lmp_mpi", "lmp_serial"})
          if (lmp.empty()) lmp = find_on_path(name);
      if (lmp.empty())
        std::cout << "LAMMPS not found (" << (opt.lammps.empty() ? "lmp, lmp_mpi, lmp_serial" : opt.lammps)
                  << "): skipping the LAMMPS rows\n";
    }
    const dem::Mat3& H = s0.cell.H;
    const bool orthogonal = (H - dem::Mat3(H.diagonal().asDiagonal())).norm() <= 1e-12 * H.norm();
    if (!lmp.empty() && !orthogonal) {
      std::cout << "The cell is not orthogonal (H has off-diagonal terms): skipping LAMMPS\n";
      lmp.clear();
    }
    fs::path workdir, data;
    std::vector<LammpsStyle> styles;
    if (!lmp.empty()) {
      workdir = opt.workdir;
      if (workdir.empty()) {
        std::string tmpl = (fs::temp_directory_path() / "bench_dem_throughput-XXXXXX").string();
        if (!mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a temp folder");
        workdir = tmpl;
      }
      fs::create_directories(workdir);
      workdir = fs::absolute(workdir);
      data = workdir / "packing.data";
      write_lammps_data(packing, data);
      std::cout << "LAMMPS: " << lmp << ", inputs from " << opt.lammps_inputs << ", data and logs in "
                << workdir.string() << '\n';

      const dem::Material& m = packing.material;
      const dem::HertzMindlin law = dem::HertzMindlin::of(m, mu);
      std::ostringstream g, h;
      g << std::setprecision(17) << "-var E " << m.young() << " -var nu " << m.poisson << " -var mu " << mu;
      h << std::setprecision(17) << "-var kn " << 4.0 / 3.0 * law.effective_modulus << " -var kt "
        << 8.0 * law.effective_shear_modulus << " -var mu " << mu;
      styles.push_back({"granular.in", "granular hertz/material + mindlin, mu = " + fmt(mu, 2, false), g.str()});
      if (!opt.no_gran_hertz_history)
        styles.push_back({"gran_hertz_history.in", "gran/hertz/history, mu = " + fmt(mu, 2, false), h.str()});
    }
    for (const LammpsStyle& style : styles)
      for (int ranks : opt.threads)
        jobs.push_back({lammps_row(style, ranks), [&, style, ranks](Row& r) {
                          return time_lammps_once(lmp, style, ranks, workdir, data, skin, opt, n, r);
                        }});

    std::cout << "Configurations, in the order of the figures below:\n";
    for (std::size_t j = 0; j < jobs.size(); ++j)
      std::cout << "  " << j + 1 << ". " << jobs[j].row.code << ", " << jobs[j].row.model << ", "
                << jobs[j].row.parallel << ' ' << jobs[j].row.parallel_kind << '\n';
    for (int r = 0; r < opt.repeats; ++r) {
      std::cout << "repeat " << r + 1 << " of " << opt.repeats << ":";
      for (Job& job : jobs) {
        if (job.failed) continue;
        job.failed = !job.run(job.row);
        std::cout << ' ' << (job.failed ? std::string("failed") : fmt(job.row.us_per_particle_step.back(), 3))
                  << std::flush;
      }
      std::cout << " us/particle-step\n";
    }
    for (const Job& job : jobs)
      if (!job.failed) rep.rows.push_back(job.row);

    // Ratios.
    auto ratio_line = [&](const Row* ours, const Row* theirs, const std::string& what) {
      if (!ours || !theirs) return;
      std::ostringstream l;
      const double x = theirs->median() / ours->median();
      // The best repeats too: other work on a shared machine only ever slows a run down, so the
      // fastest of several is the least disturbed figure of each code.
      const double best = *std::min_element(theirs->us_per_particle_step.begin(), theirs->us_per_particle_step.end()) /
                          *std::min_element(ours->us_per_particle_step.begin(), ours->us_per_particle_step.end());
      l << what << ": LAMMPS / ours = " << fmt(x, 2) << (x >= 1 ? " (ours faster)" : " (LAMMPS faster)")
        << "; in CPU time " << fmt(theirs->median_cpu_us() / ours->median_cpu_us(), 2) << "; best repeat of each "
        << fmt(best, 2);
      rep.ratio_lines.push_back(l.str());
    };
    for (int t : opt.threads) {
      const std::string per = t == 1 ? "per core (1 thread vs 1 rank)" : std::to_string(t) + " threads vs " +
                                                                            std::to_string(t) + " ranks";
      const Row* ours = find(rep.rows, "granstiff", "Hertz-Mindlin", t);
      ratio_line(ours, find(rep.rows, "LAMMPS", "granular", t), "vs granular hertz/material + mindlin, " + per);
      ratio_line(ours, find(rep.rows, "LAMMPS", "gran/hertz/history", t), "vs gran/hertz/history, " + per);
    }
    if (const Row* ours = find(rep.rows, "granstiff", "Hertz-Mindlin", opt.threads.front())) {
      for (const Row& r : rep.rows) {
        if (r.code != "LAMMPS") continue;
        std::ostringstream l;
        l << std::scientific << std::setprecision(1) << "same packing, " << r.model << ", " << r.parallel
          << " ranks: p_LAMMPS / p_ours - 1 = " << r.p_start / ours->p_start - 1.0 << " at the first step, "
          << r.p_end / ours->p_end - 1.0 << " at the last; contacts per particle " << std::fixed
          << std::setprecision(3) << r.z_start << " vs " << ours->z_start;
        rep.ratio_lines.push_back(l.str());
      }
    }
    for (const Row& r : rep.rows) {
      const dem::StepPhases& ph = r.phases;
      if (r.code != "granstiff" || ph.steps == 0) continue;
      const double total = ph.drift + ph.rebuild + ph.sweep + ph.gather + ph.rest;
      auto part = [&](const char* name, double seconds) {
        return std::string(name) + " " + fmt(100.0 * seconds / total, 0) + " % (" +
               fmt(1e6 * seconds / static_cast<double>(ph.steps), 0) + " us)";
      };
      std::ostringstream l;
      l << "where our step goes, " << r.model << ", " << r.parallel << " thread(s), per step: "
        << part("drift", ph.drift) << ", " << part("rebuilds", ph.rebuild) << ", " << part("pair sweep", ph.sweep)
        << ", " << part("gather + half-kick", ph.gather) << ", " << part("rest", ph.rest);
      if (std::isfinite(r.skipped_packs_per_step) && r.skipped_packs_per_step > 0)
        l << "; idle packs skipped: " << fmt(r.skipped_packs_per_step, 0) << " of " << fmt(r.packs, 0) << " a step";
      rep.ratio_lines.push_back(l.str());
    }
    for (int t : opt.threads) {
      const Row* fric = find(rep.rows, "granstiff", "Hertz-Mindlin", t);
      const Row* nofric = find(rep.rows, "granstiff", "Hertz, frictionless", t);
      if (!fric || !nofric) continue;
      std::ostringstream l;
      l << "frictionless saving, ours, " << t << " thread(s): " << fmt(100.0 * (1.0 - nofric->median() / fric->median()), 0)
        << " % of the step time (" << fmt(fric->median() / nofric->median(), 2) << "x)";
      rep.ratio_lines.push_back(l.str());
    }
    for (int t : opt.threads) {
      if (t == 1) continue;
      const Row* a = find(rep.rows, "granstiff", "Hertz-Mindlin", 1);
      const Row* b = find(rep.rows, "granstiff", "Hertz-Mindlin", t);
      const Row* c = find(rep.rows, "LAMMPS", "granular", 1);
      const Row* d = find(rep.rows, "LAMMPS", "granular", t);
      std::ostringstream l;
      if (a && b) l << "parallel speed-up on " << t << ": ours " << fmt(a->median() / b->median(), 2) << "x";
      if (c && d) l << ", LAMMPS granular " << fmt(c->median() / d->median(), 2) << "x";
      if (a && b) rep.ratio_lines.push_back(l.str());
    }
    {
      auto env = [](const char* name) {
        const char* v = std::getenv(name);
        return std::string(name) + "=" + (v ? v : "(unset)");
      };
      rep.header_lines.push_back("machine: " + std::to_string(std::max(1u, std::thread::hardware_concurrency())) +
                                 " hardware threads; load average before " + load0 + ", after " + load_average() +
                                 "; " + env("OMP_WAIT_POLICY") + ", " + env("OMP_PROC_BIND") +
                                 "; our pair kernel: " + dem::force_kernel_name(dem::force_kernel()));
    }

    print_text(rep, std::cout);
    if (!opt.markdown.empty()) {
      write_markdown(rep, opt.markdown);
      std::cout << "Markdown written to " << opt.markdown << '\n';
    }
  } catch (const std::exception& e) {
    std::cerr << "bench_dem_throughput: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
