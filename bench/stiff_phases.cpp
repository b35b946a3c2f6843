// Phases of the static solve beside a bare factor-and-solve of the same matrix, in the same run.
// Usage:
//   bench_stiff_phases [CHECKPOINT] [--repeats R] [--cells N] [--no-umfpack] [--no-geometric-on]
// Without a checkpoint: a disordered periodic FCC packing of 4 N^3 spheres (Hertz–Mindlin glass,
// mu = 0.4, overlaps ~4e-3 R).
//
// Two configurations, each run R times (median and min..max printed) in a child process of its
// own, so that its peak resident memory (getrusage ru_maxrss of the child) is its own:
//   1. frozen, --geometric off: K symmetric, static_solve picks CHOLMOD; bare = cholmod_analyze +
//      cholmod_factorize + cholmod_solve (6 columns) with CHOLMOD's defaults on the same matrix.
//   2. frozen, --geometric on: K not symmetric, static_solve picks UMFPACK; bare =
//      umfpack_di_symbolic + umfpack_di_numeric + 6 umfpack_di_solve with UMFPACK's defaults.
// UMFPACK runs with libstiff's controls (METIS ordering, no iterative refinement: see
// libstiff/linear/umfpack_factor.cpp); the environment variables BENCH_UMFPACK_ORDERING and BENCH_UMFPACK_IRSTEP
// change the bare call's (UMFPACK's defaults are 1 = AMD and 2).
// "The same matrix" is the one static_solve factorises (libstiff/solve/prepared_system.hpp):
// rattlers out, floppy spins tethered, rotations scaled by the mean radius.
#include <dlfcn.h>
#include <link.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "libdem/force/forces.hpp"
#include "libdem/force/neighbours.hpp"
#include "libstiff/assembly/assembly.hpp"
#include "libstiff/linear/cholmod_view.hpp"
#include "libstiff/network/floppy.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/network/rattlers.hpp"
#include "libstiff/linear/solvers.hpp"
#include "libstiff/solve/prepared_system.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "bench/child_pipe.hpp"

extern "C" {
#include <umfpack.h>
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

stiff::ContactNetwork disordered_fcc(int cells, const dem::HertzMindlin& law) {
  const double R = 1e-4, d = 2 * R * (1 - 2e-3), a = d * std::sqrt(2.0);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  dem::State s;
  s.cell.H = a * cells * dem::Mat3::Identity();
  const dem::Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  auto& p = s.particles;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const auto& b : basis) {
          const dem::Vec3 x = a * (dem::Vec3(i, j, k) + b + dem::Vec3::Constant(0.25)) +
                              2e-4 * d * dem::Vec3(u(rng), u(rng), u(rng));
          p.position.push_back(s.cell.H.inverse() * x);
          p.radius.push_back(R * (1 + 1e-3 * u(rng)));
        }
  const std::size_t n = p.radius.size();
  p.image.assign(n, dem::Int3::Zero());
  p.velocity.assign(n, dem::Vec3::Zero());
  p.angular_velocity.assign(n, dem::Vec3::Zero());
  p.mass.assign(n, 1.0);
  p.inertia.assign(n, 1.0);
  p.id.resize(n);
  s.pairs = dem::build_pairs(p, s.cell, 0.05 * R);
  dem::evaluate_forces(law, dem::Mat3::Zero(), 0.0, s);
  // Some tangential history, so that the network is frictional in earnest.
  std::vector<dem::Vec3> du(n), dt(n);
  for (std::size_t k = 0; k < n; ++k) {
    du[k] = 2e-4 * R * dem::Vec3(u(rng), u(rng), u(rng));
    dt[k] = 2e-4 * dem::Vec3(u(rng), u(rng), u(rng));
  }
  return stiff::network_from_state(dem::apply_increment(s, law, du, dt, dem::Mat3::Zero()), law);
}

// What one timed run measured (all doubles, so that a child can send it through a pipe).
enum Field {
  f_read, f_rattlers, f_assembly, f_floppy, f_ordering, f_factorisation, f_solves, f_checks, f_tensor, f_solve_total,
  f_bare_analyse, f_bare_factorise, f_bare_solve, f_bare_total, f_end_to_end,
  f_particles, f_contacts, f_unknowns, f_K_nnz, f_factor_nnz, f_flops, f_residual, f_rcond, f_bare_residual,
  f_failed, n_fields
};
using Record = std::array<double, n_fields>;

struct Bare {
  double analyse = 0, factorise = 0, solve = 0, factor_nnz = 0, flops = 0, residual = 0;
  bool failed = false;
  std::string method, ordering;
};

Bare bare_cholmod(const stiff::SparseMatrix& K, const Eigen::MatrixXd& B) {
  Bare out;
  cholmod_common c;
  cholmod_start(&c);
  c.print = 0;
  cholmod_sparse A = stiff::cholmod_view(K, 1);
  auto t0 = Clock::now();
  cholmod_factor* L = cholmod_analyze(&A, &c);
  out.analyse = since(t0);
  t0 = Clock::now();
  cholmod_factorize(&A, L, &c);
  out.factorise = since(t0);
  out.failed = c.status != CHOLMOD_OK;
  out.factor_nnz = c.lnz;
  out.flops = c.fl;
  out.method = L->is_super ? "supernodal" : "simplicial";
  const char* names[] = {"natural", "given", "AMD", "METIS", "NESDIS", "COLAMD", "postordered"};
  out.ordering = L->ordering >= 0 && L->ordering <= 6 ? names[L->ordering] : "?";
  Eigen::MatrixXd rhs = B;
  cholmod_dense b = stiff::cholmod_view(rhs);
  t0 = Clock::now();
  cholmod_dense* X = cholmod_solve(CHOLMOD_A, L, &b, &c);
  out.solve = since(t0);
  out.residual = stiff::backward_error(K, Eigen::Map<Eigen::MatrixXd>(static_cast<double*>(X->x), B.rows(), B.cols()), B);
  cholmod_free_dense(&X, &c);
  cholmod_free_factor(&L, &c);
  cholmod_finish(&c);
  return out;
}

Bare bare_umfpack(const stiff::SparseMatrix& K, const Eigen::MatrixXd& B) {
  Bare out;
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  umfpack_di_defaults(control);
  // The controls libstiff uses (umfpack_factor.cpp): METIS ordering, no iterative refinement.
  // BENCH_UMFPACK_ORDERING / BENCH_UMFPACK_IRSTEP override them (UMFPACK's defaults: 1, 2).
  control[UMFPACK_ORDERING] = UMFPACK_ORDERING_METIS;
  control[UMFPACK_IRSTEP] = 0;
  if (const char* o = std::getenv("BENCH_UMFPACK_ORDERING")) control[UMFPACK_ORDERING] = std::atoi(o);
  if (const char* o = std::getenv("BENCH_UMFPACK_IRSTEP")) control[UMFPACK_IRSTEP] = std::atoi(o);
  const int n = static_cast<int>(K.rows());
  void *symbolic = nullptr, *numeric = nullptr;
  auto t0 = Clock::now();
  int status = umfpack_di_symbolic(n, n, K.outerIndexPtr(), K.innerIndexPtr(), K.valuePtr(), &symbolic, control, info);
  out.analyse = since(t0);
  t0 = Clock::now();
  if (status == UMFPACK_OK)
    status = umfpack_di_numeric(K.outerIndexPtr(), K.innerIndexPtr(), K.valuePtr(), symbolic, &numeric, control, info);
  out.factorise = since(t0);
  if (status != UMFPACK_OK)
    std::fprintf(stderr, "bare UMFPACK: status %d; estimates: numeric %.3g GB, peak %.3g GB, %.3g flops\n", status,
                 info[UMFPACK_NUMERIC_SIZE_ESTIMATE] * info[UMFPACK_SIZE_OF_UNIT] / 1e9,
                 info[UMFPACK_PEAK_MEMORY_ESTIMATE] * info[UMFPACK_SIZE_OF_UNIT] / 1e9, info[UMFPACK_FLOPS_ESTIMATE]);
  umfpack_di_free_symbolic(&symbolic);
  out.failed = status != UMFPACK_OK;
  out.factor_nnz = info[UMFPACK_LNZ] + info[UMFPACK_UNZ];
  out.flops = info[UMFPACK_FLOPS];
  out.method = info[UMFPACK_STRATEGY_USED] == UMFPACK_STRATEGY_SYMMETRIC ? "LU, symmetric strategy" : "LU, unsymmetric";
  const int o = static_cast<int>(info[UMFPACK_ORDERING_USED]);
  out.ordering = o == UMFPACK_ORDERING_AMD ? "AMD" : o == UMFPACK_ORDERING_METIS ? "METIS" : std::to_string(o);
  if (out.failed) {
    std::fprintf(stderr, "bare UMFPACK failed, status %d\n", status);
    return out;
  }
  Eigen::MatrixXd x(B.rows(), B.cols());
  t0 = Clock::now();
  for (int k = 0; k < B.cols(); ++k) {
    const Eigen::VectorXd b = B.col(k);
    umfpack_di_solve(UMFPACK_A, K.outerIndexPtr(), K.innerIndexPtr(), K.valuePtr(), x.col(k).data(), b.data(), numeric,
                     control, info);
  }
  out.solve = since(t0);
  umfpack_di_free_numeric(&numeric);
  out.residual = stiff::backward_error(K, x, B);
  return out;
}

struct Config {
  std::string name;
  bool geometric = false;
};

// One run: read (or build) the network, the static solve, the bare factor-and-solve.
Record run_once(const std::string& checkpoint, int cells, const Config& cfg, std::string& bare_desc,
                std::string& solver_desc) {
  Record rec{};
  auto t0 = Clock::now();
  const stiff::ContactNetwork net = checkpoint.empty() ? disordered_fcc(cells, dem::HertzMindlin::of(dem::Material{}, 0.4))
                                                       : stiff::read_network(checkpoint);
  rec[f_read] = since(t0);
  stiff::SolveOptions o;
  o.geometric = cfg.geometric;
  t0 = Clock::now();
  stiff::StaticSolveResult r;
  try {
    r = stiff::static_solve(net, o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "static_solve (%s) failed: %s\n", cfg.name.c_str(), e.what());
    rec[f_failed] = 1;
    solver_desc = std::string("FAILED: ") + e.what();
  }
  rec[f_solve_total] = since(t0);
  rec[f_end_to_end] = rec[f_read] + rec[f_solve_total];
  const auto& t = r.timings;
  rec[f_rattlers] = t.rattlers, rec[f_assembly] = t.assembly, rec[f_floppy] = t.floppy, rec[f_ordering] = t.analyse;
  rec[f_factorisation] = t.factorise, rec[f_solves] = t.solve, rec[f_checks] = t.checks, rec[f_tensor] = t.tensor;
  rec[f_particles] = static_cast<double>(r.n_particles), rec[f_contacts] = static_cast<double>(r.n_contacts);
  rec[f_unknowns] = static_cast<double>(r.n_unknowns);
  rec[f_residual] = r.residual, rec[f_rcond] = r.solver.rcond;
  solver_desc = r.solver.backend + " " + r.solver.method + ", " + r.solver.ordering;
  for (const auto& w : r.warnings) solver_desc += "; warning: " + w;

  const stiff::PreparedSystem p = stiff::prepare_system(net, o);
  rec[f_K_nnz] = static_cast<double>(p.K_solve.nonZeros());
  t0 = Clock::now();
  const Bare b = cfg.geometric ? bare_umfpack(p.K_solve, p.L_scaled) : bare_cholmod(p.K_solve, p.L_scaled);
  rec[f_bare_total] = since(t0) ;
  rec[f_bare_total] = b.analyse + b.factorise + b.solve;  // without the residual check
  rec[f_bare_analyse] = b.analyse, rec[f_bare_factorise] = b.factorise, rec[f_bare_solve] = b.solve;
  rec[f_factor_nnz] = b.factor_nnz, rec[f_flops] = b.flops, rec[f_bare_residual] = b.residual;
  rec[f_failed] = rec[f_failed] || b.failed;
  bare_desc = (cfg.geometric ? "UMFPACK " : "CHOLMOD ") + b.method + ", " + b.ordering;
  return rec;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// Runs the configuration `repeats` times in one child process; the parent reads the records
// and the child's peak resident set.
bool run_config(const std::string& checkpoint, int cells, const Config& cfg, int repeats) {
  int fd[2];
  if (pipe(fd) != 0) return false;
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    std::string bare_desc, solver_desc;
    for (int k = 0; k < repeats; ++k) {
      const Record rec = run_once(checkpoint, cells, cfg, bare_desc, solver_desc);
      if (write(fd[1], rec.data(), sizeof(Record)) != static_cast<ssize_t>(sizeof(Record))) _exit(2);
    }
    char desc[1024] = {};
    std::snprintf(desc, sizeof desc, "static_solve: %s | bare: %s", solver_desc.c_str(), bare_desc.c_str());
    if (write(fd[1], desc, sizeof desc) != static_cast<ssize_t>(sizeof desc)) _exit(2);
    _exit(0);
  }
  close(fd[1]);
  std::vector<Record> recs;
  Record rec;
  for (int k = 0; k < repeats; ++k) {
    if (bench::read_fully(fd[0], rec.data(), sizeof(Record)) < sizeof(Record)) break;
    recs.push_back(rec);
  }
  char desc[1024] = {};
  bench::read_fully(fd[0], desc, sizeof desc);
  close(fd[0]);
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  if (recs.empty()) {
    std::printf("\n### %s: no run completed (child status %d)\n", cfg.name.c_str(), status);
    return false;
  }
  auto col = [&](Field f) {
    std::vector<double> v;
    for (const auto& r : recs) v.push_back(r[f]);
    return v;
  };
  auto row = [&](const char* name, Field f) {
    const auto v = col(f);
    std::printf("| %s | %.3f | %.3f..%.3f |\n", name, median(v), *std::min_element(v.begin(), v.end()),
                *std::max_element(v.begin(), v.end()));
  };
  const Record& r0 = recs.front();
  std::printf("\n### %s\n\n", cfg.name.c_str());
  std::printf("%.0f particles, %.0f contacts, %.0f unknowns, K nnz %.0f; factor nnz %.4g, %.4g flops; %s\n\n",
              r0[f_particles], r0[f_contacts], r0[f_unknowns], r0[f_K_nnz], r0[f_factor_nnz], r0[f_flops], desc);
  std::printf("| phase (%zu runs) | median s | min..max s |\n| --- | ---: | ---: |\n", recs.size());
  row(checkpoint.empty() ? "build network" : "read", f_read);
  row("rattlers", f_rattlers);
  row("assembly", f_assembly);
  row("floppy spins", f_floppy);
  row("ordering (analyse)", f_ordering);
  row("factorisation", f_factorisation);
  row("solves (6 columns)", f_solves);
  row("checks (residuals)", f_checks);
  row("tensor", f_tensor);
  row("**static_solve total**", f_solve_total);
  row("**end to end (read + static_solve)**", f_end_to_end);
  row("bare: analyse", f_bare_analyse);
  row("bare: factorise", f_bare_factorise);
  row("bare: 6 solves", f_bare_solve);
  row("**bare factor-and-solve**", f_bare_total);
  std::vector<double> ratio_solve, ratio_e2e;
  for (const auto& r : recs) {
    ratio_solve.push_back(r[f_solve_total] / r[f_bare_total]);
    ratio_e2e.push_back(r[f_end_to_end] / r[f_bare_total]);
  }
  std::printf("\nratio static_solve / bare = %.2f (per-run median), end to end / bare = %.2f (goal <= 1.2)\n",
              median(ratio_solve), median(ratio_e2e));
  std::printf("residual (static_solve) %.2e, rcond %.2e, bare residual %.2e%s\n", r0[f_residual], r0[f_rcond],
              r0[f_bare_residual], r0[f_failed] ? " — FAILED" : "");
  std::printf("peak resident memory of this configuration's process: %.0f MiB (ru_maxrss)\n", ru.ru_maxrss / 1024.0);
  return true;
}

// Which BLAS the process runs on: the loaded libraries named like one, and OpenBLAS's own
// configuration and thread count when it is there.
void print_blas() {
  std::string libs;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        const std::string name = info->dlpi_name ? info->dlpi_name : "";
        if (name.find("blas") != std::string::npos || name.find("lapack") != std::string::npos ||
            name.find("mkl") != std::string::npos)
        {
          char real[4096];
          *static_cast<std::string*>(out) += "\n  " + name;
          if (realpath(name.c_str(), real) && name != real) *static_cast<std::string*>(out) += std::string(" -> ") + real;
        }
        return 0;
      },
      &libs);
  std::printf("BLAS/LAPACK libraries loaded:%s\n", libs.empty() ? " (none found)" : libs.c_str());
  using config_fn = char* (*)();
  using threads_fn = int (*)();
  if (auto config = reinterpret_cast<config_fn>(dlsym(RTLD_DEFAULT, "openblas_get_config")))
    std::printf("OpenBLAS: %s", config());
  if (auto threads = reinterpret_cast<threads_fn>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads")))
    std::printf(", %d threads", threads());
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string checkpoint;
  int cells = 14;  // 10,976 spheres
  int repeats = 3;
  bool umfpack = true, cholmod = true;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--cells" && k + 1 < argc) cells = std::stoi(argv[++k]);
    else if (a == "--repeats" && k + 1 < argc) repeats = std::stoi(argv[++k]);
    else if (a == "--no-umfpack" || a == "--no-geometric-on") umfpack = false;
    else if (a == "--no-cholmod") cholmod = false;
    else if (a == "-h" || a == "--help") {
      std::printf("usage: %s [CHECKPOINT] [--repeats R] [--cells N] [--no-umfpack] [--no-cholmod]\n", argv[0]);
      return 0;
    } else checkpoint = a;
  }
  const char* env_blas = std::getenv("OPENBLAS_NUM_THREADS");
  const char* env_omp = std::getenv("OMP_NUM_THREADS");
  std::printf("## static solve: %s\n\nOPENBLAS_NUM_THREADS=%s OMP_NUM_THREADS=%s, %d repeats\n",
              checkpoint.empty() ? ("disordered FCC, " + std::to_string(4 * cells * cells * cells) + " spheres").c_str()
                                 : checkpoint.c_str(),
              env_blas ? env_blas : "(unset)", env_omp ? env_omp : "(unset)", repeats);
  print_blas();
  bool ok = true;
  if (cholmod) ok &= run_config(checkpoint, cells, {"frozen, --geometric off (symmetric K: CHOLMOD)", false}, repeats);
  if (umfpack) ok &= run_config(checkpoint, cells, {"frozen, --geometric on (non-symmetric K: UMFPACK)", true}, repeats);
  return ok ? 0 : 1;
}
