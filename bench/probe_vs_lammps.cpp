// bench_probe_vs_lammps: LAMMPS's velocity-driven strain probes, our DEM probes (`granstiff
// probe`) and our direct static solve (`granstiff solve --contacts frozen`, prestress terms on) on
// the same frictionless-compressed packing at mu = 1, as error against the direct solve and
// seconds (issue 5).
//
//   bench_probe_vs_lammps CHECKPOINT [--repeats 3] [--markdown FILE] [--lammps BIN] [--workdir DIR]
//                         [--zeta Z] [--no-lammps] [--long-relax N] [--threads 1]
//
// CHECKPOINT must hold a state without tangential forces (a frictionless scene, e.g.
// bench/scenes/frictionless_1500.toml's frictionless.h5): a LAMMPS data file carries no
// tangential history, so only then do both codes start from the same state. Both then probe with
// mu = 1 (every contact sticks) from exactly the stored positions (our pre-relaxation is off).
// LAMMPS runs bench/lammps/probes.in; its time is the sum of its "Loop time" lines (the loops
// only: not reading the data file 6-12 times, not setting up), which is what the issue measured.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/lammps_io.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libdem/protocol/probe.hpp"
#include "libdem/protocol/stages.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
using Matrix6 = dem::Matrix6;
using Vector6 = dem::Vector6;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

struct Row {
  std::string code, method, setting;
  std::vector<double> seconds;  // one per repeat
  double error = NAN;           // ||A - A_ref|| / ||A_ref|| (81 components), last repeat
  double error_spread = 0;      // max - min of the error over the repeats
  std::string note;
  std::string law;              // LAMMPS rows: which law, for the "vs LAMMPS converged" column
  bool reference = false;
  Matrix6 A = Matrix6::Zero();  // last repeat
};

std::string fmt(double v, const char* f) {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// --------------------------------------------------------------------------------------------
// LAMMPS

struct LammpsSetting {
  std::string law = "granular";  // granular | hertzhistory
  std::string drive = "velocity";  // velocity | remap
  std::string scheme = "central";  // central | onesided
  int nstrain = 500, nrelax = 1000;
  int repeats = 0;                 // 0: --repeats
  double zeta_factor = 1;          // times --zeta
  int dt_factor = 1;               // times our stiffness step (Verlet is stable well beyond it)
  bool reference = false;          // the converged row other rows of the same law are compared with
  std::string label() const {
    std::ostringstream s;
    s << (law == "granular" ? "pair granular" : "gran/hertz/history") << ", "
      << (drive == "velocity" ? "deform remap v + affine velocity" : "deform remap x, no velocity") << ", "
      << (scheme == "central" ? "central ±h (12 probes)" : "one-sided +h and zero probe (7)") << ", " << nstrain
      << " straining + " << nrelax << " relaxing steps";
    if (zeta_factor != 1) s << ", damping zeta × " << std::setprecision(3) << zeta_factor;
    if (dt_factor != 1) s << ", dt × " << dt_factor;
    return s.str();
  }
};

struct LammpsOutput {
  bool ok = false;
  double loop_seconds = 0, wall_seconds = 0;
  std::int64_t loop_steps = 0;
  std::map<int, Vector6> probe;  // k -> pressure tensor after relaxing (xx yy zz xy xz yz)
  std::map<int, Vector6> start;  // k -> before straining
  std::map<int, std::pair<int, int>> col_sign;
  std::string error;
};

LammpsOutput parse_probe_log(const fs::path& log) {
  LammpsOutput out;
  std::ifstream f(log);
  if (!f) {
    out.error = "no log " + log.string();
    return out;
  }
  const std::regex loop(R"(Loop time of ([0-9.eE+-]+) on ([0-9]+) procs for ([0-9]+) steps)");
  std::string line;
  std::smatch m;
  while (std::getline(f, line)) {
    if (std::regex_search(line, m, loop)) {
      out.loop_seconds += std::stod(m[1]);
      out.loop_steps += std::stoll(m[3]);
    } else if (line.rfind("PROBE ", 0) == 0 || line.rfind("START ", 0) == 0) {
      std::istringstream ls(line.substr(6));
      int k = 0, c = 0, s = 0;
      Vector6 p;
      if (!(ls >> k >> c >> s >> p[0] >> p[1] >> p[2] >> p[3] >> p[4] >> p[5])) continue;
      (line[0] == 'P' ? out.probe : out.start)[k] = p;
      out.col_sign[k] = {c, s};
    } else if (line.rfind("ERROR", 0) == 0 && out.error.empty()) {
      out.error = line;
    }
  }
  out.ok = out.error.empty() && !out.probe.empty();
  if (!out.ok && out.error.empty()) out.error = "no PROBE lines in " + log.string();
  return out;
}

// LAMMPS's pressure tensor (xx yy zz xy xz yz, compression positive) as our stress (Voigt 11 22
// 33 23 13 12, tension positive).
Vector6 sigma_of_pressure(const Vector6& p) {
  Vector6 s;
  s << -p[0], -p[1], -p[2], -p[5], -p[4], -p[3];
  return s;
}
dem::Mat3 mat_of_voigt(const Vector6& v) {
  dem::Mat3 m;
  m << v[0], v[5], v[4], v[5], v[1], v[3], v[4], v[3], v[2];
  return m;
}

// A shear column of LAMMPS's is a simple shear (a tilt): displacement gradient G with one
// off-diagonal entry h, = the symmetric strain of the column + the spin W = (G - G^T)/2. The spin
// rotates the prestress: d sigma = A : eps + W sigma0 - sigma0 W. This returns that last term for
// column c (1-based, LAMMPS script's numbering) and increment dh.
Vector6 spin_term(int c, double dh, const dem::Mat3& sigma0) {
  dem::Mat3 G = dem::Mat3::Zero();
  if (c == 4) G(1, 2) = dh;  // yz tilt: v_y ~ z
  if (c == 5) G(0, 2) = dh;  // xz tilt: v_x ~ z
  if (c == 6) G(0, 1) = dh;  // xy tilt: v_x ~ y
  const dem::Mat3 W = 0.5 * (G - G.transpose());
  return dem::voigt_of(W * sigma0 - sigma0 * W);
}

struct LammpsA {
  Matrix6 A = Matrix6::Zero();
  Matrix6 A_no_spin_correction = Matrix6::Zero();
  Vector6 sigma0 = Vector6::Zero();
};

LammpsA lammps_tensor(const LammpsOutput& o, const std::string& scheme, double h) {
  LammpsA r;
  r.sigma0 = sigma_of_pressure(o.start.at(1));
  const dem::Mat3 s0 = mat_of_voigt(r.sigma0);
  std::map<std::pair<int, int>, Vector6> sig;  // (col, sign) -> sigma after
  for (const auto& [k, p] : o.probe) sig[o.col_sign.at(k)] = sigma_of_pressure(p);
  for (int c = 1; c <= 6; ++c) {
    Vector6 ds, spin;
    double inc;
    if (scheme == "central") {
      ds = sig.at({c, 1}) - sig.at({c, -1});
      spin = spin_term(c, 2 * h, s0);
      inc = 2 * h;
    } else {
      ds = sig.at({c, 1}) - sig.at({0, 0});
      spin = spin_term(c, h, s0);
      inc = h;
    }
    r.A.col(c - 1) = (ds - spin) / inc;
    r.A_no_spin_correction.col(c - 1) = ds / inc;
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"LAMMPS's strain probes vs ours vs our direct static solve, on one frictionless packing at mu = 1"};
  std::string checkpoint, markdown, lammps, workdir, inputs = GRANSTIFF_SOURCE_DIR "/bench/lammps";
  int repeats = 3, threads = 1, long_relax = 5000;
  double zeta = 0, h = 1e-6;
  bool no_lammps = false, main_rows = false;
  app.add_option("checkpoint", checkpoint, "a frictionless state (no tangential forces)")->required();
  app.add_option("--repeats", repeats, "timed runs per row (median); the long LAMMPS row runs once");
  app.add_option("--markdown", markdown);
  app.add_option("--lammps", lammps, "LAMMPS binary (default: lmp, lmp_serial, lmp_mpi on PATH)");
  app.add_option("--workdir", workdir, "LAMMPS data file, inputs' logs (default: a new temp folder)");
  app.add_option("--lammps-inputs", inputs);
  app.add_option("--zeta", zeta, "LAMMPS relaxation: fix viscous rate gamma/m, 1/s (default 0.9/dt, the best of the scan in bench/README.md)");
  app.add_option("--strain", h, "probe strain h (both codes)");
  app.add_option("--long-relax", long_relax, "relaxing steps of the converged LAMMPS row (0: skip it)");
  app.add_flag("--no-lammps", no_lammps);
  app.add_flag("--main-rows", main_rows, "LAMMPS: only central 500+1000 and 500+250, one-sided 500+500 and the "
                                          "converged row of pair granular (for large N)");
  app.add_option("--threads", threads, "OpenMP threads for ours (LAMMPS: 1 rank)");
  CLI11_PARSE(app, argc, argv);
  omp_set_num_threads(threads);

  // ---- the state, at mu = 1
  dem::Checkpoint ck = dem::read_checkpoint(checkpoint);
  const dem::Scene scene = dem::parse_scene(ck.meta.scene_text, checkpoint);
  double max_ft = 0;
  for (const auto& f : ck.state.history.tangential_force) max_ft = std::max(max_ft, f.norm());
  if (max_ft != 0.0) {
    std::fprintf(stderr, "%s carries tangential forces (max |f_T| = %.3g N): a LAMMPS data file cannot hold them. "
                         "Use a frictionless state.\n", checkpoint.c_str(), max_ft);
    return 2;
  }
  dem::Engine engine = dem::make_engine(scene, ck.state);
  engine.set_friction(1.0);
  engine.initialise_forces();
  const dem::State& st = engine.state();
  const std::size_t n = st.particles.size();
  const double mass = st.particles.mass[0];
  for (std::size_t a = 0; a < n; ++a)
    if (st.particles.mass[a] != mass || st.particles.radius[a] != st.particles.radius[0]) {
      std::fprintf(stderr, "the LAMMPS script damps with one gamma: needs identical spheres\n");
      return 2;
    }
  const double dt = st.time_step;  // our stiffness step (safety * sqrt(m / k_max)); FIRE may grow it
  if (zeta <= 0) zeta = 0.9 / dt;
  const Vector6 sigma_ours = dem::voigt_of(engine.stress());
  const double p_ours = -engine.stress().trace() / 3;
  const dem::Material& mat = scene.material;
  const double E = 2 * mat.shear_modulus * (1 + mat.poisson);
  const dem::HertzMindlin law = engine.law();
  double D = 2 * st.particles.radius[0];

  std::vector<std::string> header;
  auto say = [&](const std::string& s) {
    header.push_back(s);
    std::fprintf(stderr, "%s\n", s.c_str());
  };
  {
    std::ostringstream s;
    s << checkpoint << ": " << n << " spheres, D = " << D << " m, G = " << mat.shear_modulus << " Pa, nu = "
      << mat.poisson << " (E = " << E << "), no tangential force stored, probed at mu = 1; dt = "
      << dt << " s (ours: the stiffness step, FIRE may lengthen it to " << scene.engine.fire.max_step_factor
      << "x; LAMMPS: fixed); p = " << p_ours / 1e3 << " kPa (ours, step 0)";
    say(s.str());
  }

  std::vector<Row> rows;
  // ---- reference: the direct static solve (frozen, prestress terms on) = granstiff solve CKPT --contacts frozen
  stiff::SolveOptions frozen;
  frozen.contacts = stiff::ContactMode::frozen;
  frozen.geometric = true;
  stiff::StaticSolveResult ref;
  Row ref_row{"granstiff", "direct static solve (A_ref)", "", {}, 0, 0, "", "", false, Matrix6::Zero()};
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    ref = stiff::static_solve(stiff::network_from_state(engine.state(), engine.law()), frozen);
    ref_row.seconds.push_back(since(t0));
  }
  ref_row.setting = "frozen, prestress terms on, " + ref.solver.backend;
  rows.push_back(ref_row);
  const double ref_norm = stiff::frobenius_norm(ref.A);
  auto error_of = [&](const Matrix6& A) { return stiff::frobenius_norm(A - ref.A) / ref_norm; };
  std::fprintf(stderr, "reference: %s, %.2f s (median), defect %.2e\n", ref.solver.backend.c_str(),
               median(ref_row.seconds), stiff::major_symmetry_defect(ref.A));

  // ---- our probes, from the stored state (no pre-relaxation: LAMMPS starts from it too)
  std::int64_t ours_max_slid = 0;
  struct OurSetting {
    bool central;
    double tol;
    bool zero_probe = true;  // central: the drift cancels in the difference anyway
  };
  for (const OurSetting os : {OurSetting{false, 1e-7}, OurSetting{false, 1e-8}, OurSetting{true, 1e-7},
                              OurSetting{true, 1e-8}, OurSetting{true, 1e-7, false}, OurSetting{true, 1e-8, false},
                              OurSetting{true, 1e-10, false}}) {
    const bool converged_row = os.tol < 1e-9;  // the reference of the "vs own converged" column
    Row row{"granstiff",
            !os.central ? "DEM probes, one-sided + zero probe (7)"
                        : os.zero_probe ? "DEM probes, central ±h (12 + 2 zero probes)" : "DEM probes, central ±h (12)",
            "", {}, NAN, 0, "", "", false, Matrix6::Zero()};
    std::vector<double> errs;
    std::int64_t steps = 0;
    Matrix6 A_last = Matrix6::Zero();
    for (int r = 0; r < (converged_row ? 1 : repeats); ++r) {
      dem::ProbeSettings s;
      s.strain = h;
      s.tolerance = os.tol;
      s.prerelax_factor = 0;
      s.subtract_drift = os.zero_probe;
      s.max_steps = 400000;
      s.direction = dem::ProbeDirection::loading;
      const auto t0 = Clock::now();
      const dem::ProbeResult lo = dem::run_probes(engine, s);
      Matrix6 A = lo.A;
      steps = lo.zero.steps;
      for (const auto& c : lo.columns) {
        steps += c.run.steps;
        ours_max_slid = std::max(ours_max_slid, c.run.changes.slid);
      }
      if (os.central) {
        s.direction = dem::ProbeDirection::unloading;
        const dem::ProbeResult un = dem::run_probes(engine, s);
        A = 0.5 * (lo.A + un.A);
        steps += un.zero.steps;
        for (const auto& c : un.columns) {
          steps += c.run.steps;
          ours_max_slid = std::max(ours_max_slid, c.run.changes.slid);
        }
      }
      row.seconds.push_back(since(t0));
      errs.push_back(error_of(A));
      A_last = A;
    }
    row.law = "ours";
    row.reference = converged_row;
    row.A = A_last;
    char b[160];
    std::snprintf(b, sizeof b, "h %.0e, 100 straining steps, relaxed (FIRE) to UFR %.0e: %lld steps in all", h, os.tol,
                  static_cast<long long>(steps));
    row.setting = b;
    row.error = errs.back();
    row.error_spread = *std::max_element(errs.begin(), errs.end()) - *std::min_element(errs.begin(), errs.end());
    std::fprintf(stderr, "ours %s %s: %.2f s, error %.2e\n", row.method.c_str(), row.setting.c_str(),
                 median(row.seconds), row.error);
    rows.push_back(row);
  }
  say("ours: contacts flagged sliding in any probe column at mu = 1: " + std::to_string(ours_max_slid) +
      " (at most, per column)");

  // ---- LAMMPS
  std::string lmp;
  if (!no_lammps) {
    for (const char* name : {"lmp", "lmp_serial", "lmp_mpi"})
      if (lmp.empty()) lmp = bench::find_on_path(lammps.empty() ? name : lammps);
    if (lmp.empty()) std::fprintf(stderr, "no LAMMPS binary found: LAMMPS rows skipped\n");
  }
  if (!lmp.empty()) {
    if (workdir.empty()) {
      workdir = (fs::temp_directory_path() / ("probe_vs_lammps." + std::to_string(getpid()))).string();
    }
    fs::create_directories(workdir);
    const fs::path data = fs::path(workdir) / "packing.data";
    bench::write_lammps_data(st, checkpoint, data, true);
    std::fprintf(stderr, "LAMMPS: %s, work folder %s\n", lmp.c_str(), workdir.c_str());

    auto S = [](std::string law, std::string drive, std::string scheme, int ns, int nr, int reps = 0) {
      LammpsSetting l;
      l.law = law, l.drive = drive, l.scheme = scheme, l.nstrain = ns, l.nrelax = nr, l.repeats = reps;
      return l;
    };
    std::vector<LammpsSetting> settings = {
        S("granular", "velocity", "central", 500, 1000), S("granular", "velocity", "central", 500, 500),
        S("granular", "velocity", "central", 500, 250),  S("granular", "velocity", "central", 500, 100),
        S("granular", "velocity", "central", 200, 250),  S("granular", "velocity", "central", 100, 250),
        S("granular", "velocity", "central", 100, 100),  S("granular", "velocity", "onesided", 500, 500),
        S("granular", "velocity", "onesided", 500, 250), S("granular", "velocity", "onesided", 100, 250),
        S("hertzhistory", "velocity", "central", 500, 500),
    };
    if (main_rows)
      settings = {S("granular", "velocity", "central", 500, 1000), S("granular", "velocity", "central", 500, 250),
                  S("granular", "velocity", "central", 100, 250), S("granular", "velocity", "onesided", 500, 250)};
    else {
      settings.push_back(S("granular", "velocity", "central", 250, 500, 1));  // ours FIRE lengthens dt up to 2.5x
      settings.back().dt_factor = 2;
      settings.push_back(S("granular", "remap", "central", 500, 1000, 1));
      // the damping: the first row's setting at other zeta (the time is the first row's)
      for (double f : {1.0 / 90, 1.0 / 30, 1.0 / 9, 1.0 / 3, 5.0 / 3}) {
        settings.push_back(S("granular", "velocity", "central", 500, 1000, 1));
        settings.back().zeta_factor = f;
      }
    }
    // converged LAMMPS, per law: what its contact law gives against our A_ref (lever arms, see
    // the README), and the reference of the "vs LAMMPS converged" column
    if (long_relax > 0)
      for (const char* law : {"granular", "hertzhistory"}) {
        if (main_rows && std::string(law) != "granular") continue;
        settings.push_back(S(law, "velocity", "central", 500, long_relax, 1));
        settings.back().reference = true;
      }
    bool pressure_said = false;
    int run_id = 0;
    for (const LammpsSetting& ls : settings) {
      Row row{"LAMMPS", ls.drive == "velocity" ? "velocity-driven probes" : "position-remap probes", ls.label(), {}, NAN, 0, "", "", false, Matrix6::Zero()};
      std::vector<double> errs;
      const int reps = ls.repeats > 0 ? ls.repeats : repeats;
      LammpsA last;
      for (int r = 0; r < reps; ++r) {
        const fs::path log = fs::path(workdir) / ("probes-" + std::to_string(run_id++) + ".log");
        std::ostringstream cmd;
        char num[512];
        std::snprintf(num, sizeof num,
                      " -var E %.17g -var nu %.17g -var mu 1 -var kn %.17g -var kt %.17g -var skin %.17g -var dt %.17g"
                      " -var h %.17g -var zeta %.17g -var mass %.17g",
                      E, mat.poisson, 4.0 / 3.0 * law.effective_modulus, 8.0 * law.effective_shear_modulus,
                      scene.engine.skin, dt * ls.dt_factor, h, zeta * ls.zeta_factor, mass);
        cmd << "cd " << bench::shell_quote(workdir) << " && OMP_NUM_THREADS=1 " << bench::shell_quote(lmp)
            << " -nocite -screen none -log " << bench::shell_quote(log.string()) << " -in "
            << bench::shell_quote((fs::path(inputs) / "probes.in").string()) << " -var data "
            << bench::shell_quote(data.string()) << " -var law " << ls.law << " -var drive " << ls.drive
            << " -var scheme " << ls.scheme << " -var nstrain " << ls.nstrain << " -var nrelax " << ls.nrelax << num
            << " > " << bench::shell_quote(log.string() + ".out") << " 2>&1";
        std::error_code ec;
        fs::remove(log, ec);
        const auto t0 = Clock::now();
        const int status = std::system(cmd.str().c_str());
        const double wall = since(t0);
        LammpsOutput o = parse_probe_log(log);
        if (status != 0 || !o.ok) {
          std::fprintf(stderr, "LAMMPS failed (status %d): %s\n  %s\n", status, o.error.c_str(), cmd.str().c_str());
          row.note = "failed: " + o.error;
          break;
        }
        o.wall_seconds = wall;
        last = lammps_tensor(o, ls.scheme, h);
        row.seconds.push_back(o.loop_seconds);
        errs.push_back(error_of(last.A));
        char b[200];
        std::snprintf(b, sizeof b, "process wall %.2f s, %lld steps", wall, static_cast<long long>(o.loop_steps));
        row.note = b;
        if (!pressure_said) {
          pressure_said = true;
          const double p_l = -(last.sigma0[0] + last.sigma0[1] + last.sigma0[2]) / 3;
          char s[300];
          std::snprintf(s, sizeof s,
                        "step 0: p = %.6f kPa (ours) vs %.6f kPa (LAMMPS %s), relative difference %.1e; "
                        "whole stress tensor %.1e",
                        p_ours / 1e3, p_l / 1e3, ls.law.c_str(), std::abs(p_l - p_ours) / p_ours,
                        (last.sigma0 - sigma_ours).norm() / sigma_ours.norm());
          say(s);
        }
      }
      if (errs.empty()) {
        rows.push_back(row);
        continue;
      }
      row.error = errs.back();
      row.error_spread = *std::max_element(errs.begin(), errs.end()) - *std::min_element(errs.begin(), errs.end());
      row.law = ls.law;
      row.reference = ls.reference;
      row.A = last.A;
      if (&ls == &settings.front()) {
        char s[200];
        std::snprintf(s, sizeof s, "the simple shear's spin correction (W sigma0 - sigma0 W) changes that row's error by %.1e",
                      error_of(last.A_no_spin_correction) - error_of(last.A));
        say(s);
      }
      std::fprintf(stderr, "LAMMPS %s: loop %.2f s, error %.2e (%s)\n", row.setting.c_str(), median(row.seconds),
                   row.error, row.note.c_str());
      rows.push_back(row);
    }
    char s[200];
    std::snprintf(s, sizeof s, "LAMMPS relaxation: fix viscous, gamma = zeta m, zeta = %.4g 1/s (= %.3g / dt)", zeta,
                  zeta * dt);
    say(s);
  }

  // ---- table
  std::ostringstream md;
  for (const auto& l : header) md << "- " << l << '\n';
  md << "- times: ours wall (" << threads << " thread), LAMMPS the sum of its Loop time lines (1 rank); median of "
     << repeats << " (min..max); error ‖A − A_ref‖/‖A_ref‖ over the 81 components (spread over the repeats); "
        "vs own converged: ‖A − A_conv‖/‖A_ref‖ with A_conv the same code's (and law's) converged row at the same h, "
        "i.e. the probes' own convergence, without the difference between the contact laws\n\n";
  md << "| code | method | setting | s (median) | min..max | error | error × s | vs own converged | note |\n"
        "|---|---|---|---:|---|---:|---:|---:|---|\n";
  for (const Row& r : rows) {
    std::string vs_conv = "–";
    for (const Row& c : rows)
      if (!r.law.empty() && c.reference && c.law == r.law && &c != &r)
        vs_conv = fmt(stiff::frobenius_norm(r.A - c.A) / ref_norm, "%.1e");
    if (r.reference) vs_conv = "(itself)";
    if (r.seconds.empty()) {
      md << "| " << r.code << " | " << r.method << " | " << r.setting << " | – | – | – | – | – | " << r.note << " |\n";
      continue;
    }
    const double med = median(r.seconds);
    const auto mm = std::minmax_element(r.seconds.begin(), r.seconds.end());
    md << "| " << r.code << " | " << r.method << " | " << r.setting << " | " << fmt(med, "%.2f") << " | "
       << fmt(*mm.first, "%.2f") << ".." << fmt(*mm.second, "%.2f") << " | "
       << (r.error == 0 ? std::string("0") : fmt(r.error, "%.1e"))
       << (r.error_spread > 0 ? " (±" + fmt(r.error_spread / 2, "%.0e") + ")" : "") << " | "
       << (r.error == 0 ? std::string("–") : fmt(r.error * med, "%.1e")) << " | " << vs_conv << " | " << r.note << " |\n";
  }
  std::fputs(md.str().c_str(), stdout);
  if (!markdown.empty()) std::ofstream(markdown) << md.str();
  return 0;
}
