// How the static solve grows with N: the quick (1,000 spheres) and reference (10,000)
// isotropic checkpoints, and periodic replicas of them (nx x ny x nz copies of the cell: the same
// network, so the same A, which is checked), solved frozen with --geometric off (CHOLMOD).
// Usage:
//   bench_stiff_scaling [--quick FILE] [--reference FILE] [--full-max N] [--umfpack-max N] [--repeats R]
//                       [--min-spheres N]
// Each size runs in a child process of its own, so that its peak resident memory (ru_maxrss of
// the child) is its own. Above --full-max unknowns (default 250,000, i.e. up to 40,000 spheres)
// only the symbolic analysis runs: CHOLMOD's exact factor size and flop count, and a predicted
// factorisation time at the flop rate of the largest full run. Up to --umfpack-max spheres
// (default 10,000) the default solve (--geometric on, UMFPACK) is timed too.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "libstiff/assembly/assembly.hpp"
#include "libstiff/linear/cholmod_view.hpp"
#include "libstiff/network/floppy.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/network/rattlers.hpp"
#include "libstiff/solve/prepared_system.hpp"
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "bench/child_pipe.hpp"


namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// nx x ny x nz copies of a periodic network: copy c of particle p is p + n_p * c, contact (i, j,
// shift s) of copy c joins copy c of i to copy (c + s) mod n of j with shift floor((c + s) / n).
// Branches, forces and springs are unchanged.
stiff::ContactNetwork replicate(const stiff::ContactNetwork& a, const std::array<int, 3>& n) {
  if (n[0] * n[1] * n[2] == 1) return a;
  stiff::ContactNetwork b;
  b.friction = a.friction;
  b.cell = a.cell * dem::Vec3(n[0], n[1], n[2]).asDiagonal();
  const std::size_t np = a.n_particles(), copies = static_cast<std::size_t>(n[0] * n[1] * n[2]);
  auto copy_index = [&](int x, int y, int z) { return static_cast<std::size_t>((z * n[1] + y) * n[0] + x); };
  b.position.reserve(np * copies);
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x)
        for (std::size_t p = 0; p < np; ++p) {
          b.position.push_back(a.position[p] + a.cell * dem::Vec3(x, y, z));
          b.radius.push_back(a.radius[p]);
          b.id.push_back(a.id[p] + static_cast<std::int64_t>(copy_index(x, y, z) * np));
        }
  const std::size_t nc = a.n_contacts();
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x)
        for (std::size_t c = 0; c < nc; ++c) {
          const dem::Int3& s = a.shift[c];
          const int to[3] = {x + s[0], y + s[1], z + s[2]};
          dem::Int3 shift;
          int wrapped[3];
          for (int k = 0; k < 3; ++k) {
            shift[k] = to[k] >= 0 ? to[k] / n[k] : -((-to[k] + n[k] - 1) / n[k]);
            wrapped[k] = to[k] - shift[k] * n[k];
          }
          b.first.push_back(static_cast<std::int32_t>(a.first[c] + copy_index(x, y, z) * np));
          b.second.push_back(static_cast<std::int32_t>(a.second[c] + copy_index(wrapped[0], wrapped[1], wrapped[2]) * np));
          b.shift.push_back(shift);
          b.branch.push_back(a.branch[c]);
          b.distance.push_back(a.distance[c]);
          b.normal.push_back(a.normal[c]);
          b.overlap.push_back(a.overlap[c]);
          b.normal_force.push_back(a.normal_force[c]);
          b.tangential_force.push_back(a.tangential_force[c]);
          b.normal_stiffness.push_back(a.normal_stiffness[c]);
          b.tangential_stiffness.push_back(a.tangential_stiffness[c]);
          b.sliding.push_back(a.sliding[c]);
        }
  return b;
}

// What one child measured.
struct Record {
  double particles = 0, contacts = 0, unknowns = 0, K_nnz = 0, factor_nnz = 0, flops = 0;
  double read = 0, replicate = 0, rattlers = 0, assembly = 0, floppy = 0, ordering = 0, factorisation = 0, solves = 0,
         tensor = 0, total = 0, residual = 0, rcond = 0;
  double bare = 0;  // bare cholmod_analyze + cholmod_factorize + cholmod_solve (6 columns) of the same K
  double full = 0;  // 1: solved; 0: analysis only
  double failed = 0;
  std::array<double, 36> A{};
  char backend[64] = {};
};

Record run_child(const std::string& path, const std::array<int, 3>& n, bool full, bool geometric) {
  Record rec;
  auto t0 = Clock::now();
  const stiff::ContactNetwork base = stiff::read_network(path);
  rec.read = since(t0);
  t0 = Clock::now();
  const stiff::ContactNetwork net = replicate(base, n);
  rec.replicate = since(t0);
  rec.particles = static_cast<double>(net.n_particles());
  rec.contacts = static_cast<double>(net.n_contacts());
  rec.full = full;
  stiff::SolveOptions o;
  o.geometric = geometric;
  if (full) {
    t0 = Clock::now();
    try {
      const stiff::StaticSolveResult r = stiff::static_solve(net, o);
      rec.total = since(t0);
      const auto& t = r.timings;
      rec.rattlers = t.rattlers, rec.assembly = t.assembly, rec.floppy = t.floppy, rec.ordering = t.analyse;
      rec.factorisation = t.factorise, rec.solves = t.solve, rec.tensor = t.tensor;
      rec.unknowns = static_cast<double>(r.n_unknowns);
      rec.factor_nnz = r.solver.factor_nonzeros, rec.flops = r.solver.flops;
      rec.residual = r.residual, rec.rcond = r.solver.rcond;
      std::snprintf(rec.backend, sizeof rec.backend, "%s%s", r.solver.backend.c_str(), r.singular ? " (singular!)" : "");
      for (int k = 0; k < 36; ++k) rec.A[k] = r.A.data()[k];
    } catch (const std::exception& e) {
      std::fprintf(stderr, "  %s x%dx%dx%d: %s\n", path.c_str(), n[0], n[1], n[2], e.what());
      rec.failed = 1;
      return rec;
    }
    // K's size, from a second assembly (after the solve has freed its factor), and the bare
    // CHOLMOD factor-and-solve of it with CHOLMOD's defaults (what the solve's overhead is measured against).
    const stiff::SparseMatrix K = stiff::prepare_system(net, o).K_solve;
    rec.K_nnz = static_cast<double>(K.nonZeros());
    if (!geometric) {
      cholmod_common c;
      cholmod_start(&c);
      c.print = 0;
      cholmod_sparse A = stiff::cholmod_view(K, 1);
      Eigen::MatrixXd B = Eigen::MatrixXd::Ones(K.rows(), 6);
      cholmod_dense b = stiff::cholmod_view(B);
      t0 = Clock::now();
      cholmod_factor* L = cholmod_analyze(&A, &c);
      cholmod_factorize(&A, L, &c);
      cholmod_dense* X = cholmod_solve(CHOLMOD_A, L, &b, &c);
      rec.bare = since(t0);
      cholmod_free_dense(&X, &c);
      cholmod_free_factor(&L, &c);
      cholmod_finish(&c);
    }
  } else {
    // Symbolic analysis only, of the same matrix, with CHOLMOD's settings in libstiff.
    t0 = Clock::now();
    const stiff::SparseMatrix K = stiff::prepare_system(net, o).K_solve;
    rec.assembly = since(t0);
    rec.unknowns = static_cast<double>(K.rows());
    rec.K_nnz = static_cast<double>(K.nonZeros());
    cholmod_common c;
    cholmod_start(&c);
    c.print = 0;
    c.supernodal = CHOLMOD_SUPERNODAL;
    cholmod_sparse A = stiff::cholmod_view(K, 1);
    t0 = Clock::now();
    cholmod_factor* L = cholmod_analyze(&A, &c);
    rec.ordering = since(t0);
    rec.factor_nnz = c.lnz;
    rec.flops = c.fl;
    std::snprintf(rec.backend, sizeof rec.backend, "cholmod (analysis only)");
    cholmod_free_factor(&L, &c);
    cholmod_finish(&c);
  }
  return rec;
}

bool run(const std::string& path, const std::array<int, 3>& n, bool full, bool geometric, Record& out, double& peak_mib) {
  int fd[2];
  if (pipe(fd) != 0) return false;
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    const Record rec = run_child(path, n, full, geometric);
    const bool ok = write(fd[1], &rec, sizeof rec) == static_cast<ssize_t>(sizeof rec);
    _exit(ok ? 0 : 2);
  }
  close(fd[1]);
  const std::size_t got = bench::read_fully(fd[0], &out, sizeof out);
  close(fd[0]);
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  peak_mib = ru.ru_maxrss / 1024.0;
  if (got < sizeof out) {
    std::printf("| %s x%d%d%d | child failed (status %d; out of memory?) |\n", path.c_str(), n[0], n[1], n[2], status);
    return false;
  }
  return !out.failed;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

// Median over runs of static_solve's total / the bare factor-and-solve, run by run.
double ratio_median(const std::vector<Record>& recs) {
  std::vector<double> v;
  for (const auto& r : recs)
    if (r.bare > 0) v.push_back(r.total / r.bare);
  return median(v);
}

}  // namespace

int main(int argc, char** argv) {
  std::string quick = "runs/quick/isotropic.h5", reference = "runs/reference/isotropic.h5";
  double full_max = 250000, umfpack_max = 10000, min_spheres = 0;
  int repeats = 1;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() { return k + 1 < argc ? std::string(argv[++k]) : std::string(); };
    if (a == "--quick") quick = next();
    else if (a == "--reference") reference = next();
    else if (a == "--full-max") full_max = std::stod(next());
    else if (a == "--umfpack-max") umfpack_max = std::stod(next());
    else if (a == "--repeats") repeats = std::stoi(next());
    else if (a == "--min-spheres") min_spheres = std::stod(next());
    else {
      std::printf("usage: %s [--quick FILE] [--reference FILE] [--full-max UNKNOWNS] [--umfpack-max SPHERES] "
                  "[--repeats R] [--min-spheres N]\n", argv[0]);
      return a == "-h" || a == "--help" ? 0 : 1;
    }
  }
  struct Size {
    std::string path;
    std::array<int, 3> n;
  };
  std::vector<Size> sizes;
  for (const auto& path : {quick, reference})
    for (const std::array<int, 3>& n : {std::array<int, 3>{1, 1, 1}, {2, 1, 1}, {2, 2, 1}, {2, 2, 2}})
      sizes.push_back({path, n});

  std::printf("## static solve vs N (frozen; CHOLMOD with --geometric off, UMFPACK with it on)\n\n");
  std::printf("| spheres | copies | solver | unknowns | K nnz | factor nnz | factor flops | read + replicate s |"
              " rattlers s | assembly s | floppy s | ordering s | factorisation s | solves s | tensor s | total s |"
              " GFlop/s | peak MiB | |A - A_cell|/|A| | bare CHOLMOD s | total / bare |\n");
  std::printf("|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::vector<std::array<double, 36>> cell_A(2);
  std::vector<bool> have_cell_A(2, false);
  double rate = 0;  // flop rate of the largest full CHOLMOD factorisation
  std::vector<std::pair<Record, Record>> cube_pairs;  // CHOLMOD: (cell, its 2x2x2 replica)
  std::vector<Record> cell_record(2);
  for (const Size& s : sizes) {
    for (bool geometric : {false, true}) {
      const double copies = s.n[0] * s.n[1] * s.n[2];
      const double n_spheres_estimate = copies * (s.path == quick ? 1000 : 10000);
      if ((geometric && n_spheres_estimate > umfpack_max) || n_spheres_estimate < min_spheres) continue;
      const bool full = n_spheres_estimate * 6 <= full_max;
      std::vector<Record> recs;
      double peak = 0;
      for (int k = 0; k < (full ? repeats : 1); ++k) {
        Record rec;
        double p = 0;
        if (!run(s.path, s.n, full, geometric, rec, p)) break;
        recs.push_back(rec);
        peak = std::max(peak, p);
      }
      if (recs.empty()) continue;
      auto med = [&](double Record::*f) {
        std::vector<double> v;
        for (const auto& r : recs) v.push_back(r.*f);
        return median(v);
      };
      const Record& r = recs.front();
      double dA = 0;
      const int which = s.path == quick ? 0 : 1;
      if (r.full && !geometric) {
        if (copies == 1) cell_A[which] = r.A, have_cell_A[which] = true;
        double num = 0, den = 0;
        for (int k = 0; k < 36; ++k) num += std::pow(r.A[k] - cell_A[which][k], 2), den += std::pow(cell_A[which][k], 2);
        dA = std::sqrt(num / den);
      }
      const double fact = med(&Record::factorisation);
      if (r.full && !geometric && fact > 0) rate = r.flops / fact;
      if (!geometric) {
        Record m = r;
        m.factorisation = fact;
        if (copies == 1 && r.full) cell_record[which] = m;
        if (copies == 8 && cell_record[which].unknowns > 0) cube_pairs.push_back({cell_record[which], m});
      }
      char dA_text[32] = "–";
      if (r.full && !geometric && have_cell_A[which]) std::snprintf(dA_text, sizeof dA_text, "%.1e", dA);
      if (r.full)
        std::printf("| %.0f | %dx%dx%d | %s | %.0f | %.3g | %.3g | %.3g | %.2f | %.3f | %.2f | %.2f | %.2f | %.2f | %.2f | "
                    "%.3f | %.2f | %.1f | %.0f | %s | %s | %s |\n",
                    r.particles, s.n[0], s.n[1], s.n[2], r.backend, r.unknowns, r.K_nnz, r.factor_nnz, r.flops,
                    med(&Record::read) + med(&Record::replicate), med(&Record::rattlers), med(&Record::assembly),
                    med(&Record::floppy), med(&Record::ordering), fact, med(&Record::solves), med(&Record::tensor),
                    med(&Record::total), r.flops / fact / 1e9, peak, dA_text,
                    geometric ? "–" : std::to_string(med(&Record::bare)).substr(0, 5).c_str(),
                    geometric ? "–" : std::to_string(ratio_median(recs)).substr(0, 4).c_str());
      else
        std::printf("| %.0f | %dx%dx%d | %s | %.0f | %.3g | %.3g | %.3g | %.2f | – | %.2f (assembly + floppy) | – | "
                    "%.2f | **%.0f (predicted at %.1f GFlop/s)** | – | – | – | – | %.0f | – | – | – |\n",
                    r.particles, s.n[0], s.n[1], s.n[2], r.backend, r.unknowns, r.K_nnz, r.factor_nnz, r.flops,
                    r.read + r.replicate, r.assembly, r.ordering, rate > 0 ? r.flops / rate : 0, rate / 1e9, peak);
    }
  }
  // Growth between a cell and its 2x2x2 replica (same shape, 8x the unknowns): exponents of the
  // factor size, flops and factorisation time in the number of unknowns (predicted time when the
  // replica was only analysed).
  std::printf("\n| cell -> 2x2x2 | unknowns | factor nnz ~ n^ | flops ~ n^ | factorisation time ~ n^ |\n|---|---:|---:|---:|---:|\n");
  for (const auto& [a, b] : cube_pairs) {
    const double x = std::log(b.unknowns / a.unknowns);
    const double tb = b.full ? b.factorisation : b.flops / rate;
    std::printf("| %.0f -> %.0f spheres | %.0f -> %.0f | %.2f | %.2f | %.2f%s |\n", a.particles, b.particles, a.unknowns,
                b.unknowns, std::log(b.factor_nnz / a.factor_nnz) / x, std::log(b.flops / a.flops) / x,
                std::log(tb / a.factorisation) / x, b.full ? "" : " (predicted)");
  }
  return 0;
}
