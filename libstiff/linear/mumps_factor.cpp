// LU factors of a general K by MUMPS (sequential, multifrontal, METIS ordering). On the
// prestressed contact networks its factorisation takes ~0.5x UMFPACK's time and its solves ~0.15x
// (10,000 spheres: 13 s against 27 s, 0.23 s against 1.7 s for six columns; bench/README.md): K's
// pattern is symmetric and MUMPS eliminates on that pattern's tree, where UMFPACK's fronts grow
// with its unsymmetric pivoting (1.7e8 factor entries against 1.2e8).
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <dmumps_c.h>

#include "libstiff/linear/cholmod_view.hpp"
#include "libstiff/solve/stopwatch.hpp"
#include "libstiff/linear/solvers.hpp"

namespace stiff {

namespace {

// MUMPS's control arrays are 1-based in its documentation.
int& icntl(DMUMPS_STRUC_C& id, int k) { return id.icntl[k - 1]; }
double& cntl(DMUMPS_STRUC_C& id, int k) { return id.cntl[k - 1]; }
int infog(const DMUMPS_STRUC_C& id, int k) { return id.infog[k - 1]; }

constexpr int use_comm_world = -987654;  // MUMPS's "no MPI communicator" for the sequential library
// A pivot below this fraction of ||K||_inf counts as null: K is numerically singular (the same
// threshold static_solve applies to UMFPACK's and CHOLMOD's pivot ratio).
constexpr double null_pivot_threshold = 1e-13;

std::string ordering_name(int o) {
  switch (o) {
    case 0: return "AMD";
    case 1: return "given";
    case 2: return "AMF";
    case 3: return "SCOTCH";
    case 4: return "PORD";
    case 5: return "METIS";
    case 6: return "QAMD";
    default: return "unknown";
  }
}

// MUMPS's position of each unknown in the pivot order (1-based), from METIS on K's pattern (which
// assembly makes symmetric) through CHOLMOD; empty if METIS fails. Not MUMPS's own SCOTCH: it is
// randomised, and the same K then gave 3.66e11 to 3.78e11 flops and answers 2e-9 apart (rcond ~1e-7)
// from one run to the next. Debian's sequential MUMPS has no METIS of its own.
std::vector<int> metis_positions(const SparseMatrix& K) {
  cholmod_common c;
  cholmod_start(&c);
  c.print = 0;
  cholmod_sparse A = cholmod_view(K, 1);
  std::vector<int> order(static_cast<std::size_t>(K.rows()));
  const int ok = cholmod_metis(&A, nullptr, 0, 1, order.data(), &c);
  cholmod_finish(&c);
  if (!ok) return {};
  std::vector<int> position(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) position[static_cast<std::size_t>(order[k])] = static_cast<int>(k) + 1;
  return position;
}

}  // namespace

struct MumpsFactor::Mumps {
  DMUMPS_STRUC_C id{};
  std::vector<int> row, col;  // 1-based triplets; MUMPS reads them again when it refines
  std::vector<double> value;
  std::vector<int> position;  // the pivot order handed to MUMPS
};

MumpsFactor::MumpsFactor(const SparseMatrix& K, SolverReport& report)
    : mumps_(std::make_unique<Mumps>()), rows_(static_cast<int>(K.rows())) {
  report.backend = "mumps";
  Mumps& m = *mumps_;
  m.row.reserve(K.nonZeros());
  m.col.reserve(K.nonZeros());
  m.value.reserve(K.nonZeros());
  for (int c = 0; c < K.outerSize(); ++c)
    for (SparseMatrix::InnerIterator it(K, c); it; ++it) {
      m.row.push_back(static_cast<int>(it.row()) + 1);
      m.col.push_back(c + 1);
      m.value.push_back(it.value());
    }
  DMUMPS_STRUC_C& id = m.id;
  id.job = -1;
  id.par = 1;
  id.sym = 0;
  id.comm_fortran = use_comm_world;
  dmumps_c(&id);
  if (infog(id, 1) < 0) throw std::runtime_error("MUMPS initialisation failed (INFOG(1) = " + std::to_string(infog(id, 1)) + ")");
  icntl(id, 1) = -1;  // no messages: failures come back through INFOG and the report
  icntl(id, 2) = -1;
  icntl(id, 3) = -1;
  icntl(id, 4) = 0;
  m.position = metis_positions(K);
  icntl(id, 7) = m.position.empty() ? 0 : 1;  // METIS's order, given; AMD if METIS failed
  if (!m.position.empty()) id.perm_in = m.position.data();
  icntl(id, 14) = 40;  // working-space margin over the analysis's estimate, percent
  icntl(id, 24) = 1;   // detect null pivots...
  cntl(id, 3) = null_pivot_threshold;  // ...below this times ||K||
  id.n = rows_;
  id.nnz = static_cast<std::int64_t>(m.value.size());
  id.irn = m.row.data();
  id.jcn = m.col.data();
  id.a = m.value.data();
  auto t0 = Clock::now();
  id.job = 1;
  dmumps_c(&id);
  report.analyse_seconds = seconds_since(t0);
  if (infog(id, 1) < 0) throw std::runtime_error("MUMPS analysis failed (INFOG(1) = " + std::to_string(infog(id, 1)) + ")");
  report.ordering = m.position.empty() ? ordering_name(infog(id, 7)) : "METIS";
  t0 = Clock::now();
  // Out of working space (-8, -9): MUMPS's estimate was short; retry with a wider margin.
  for (int attempt = 0;; ++attempt) {
    id.job = 2;
    dmumps_c(&id);
    if ((infog(id, 1) != -8 && infog(id, 1) != -9) || attempt == 3) break;
    icntl(id, 14) *= 2;
  }
  report.factorise_seconds = seconds_since(t0);
  report.method = "LU (multifrontal)";
  report.factor_nonzeros = static_cast<double>(infog(id, 29) >= 0 ? infog(id, 29) : -1e6 * infog(id, 29));
  report.flops = id.rinfog[2];
  const int status = infog(id, 1);
  if (status == -10 || (status >= 0 && infog(id, 28) > 0)) {
    report.failed = true;
    report.problem = "K is numerically singular (MUMPS: " + std::to_string(std::max(infog(id, 28), 1)) +
                     " pivot(s) below 1e-13 ||K||)";
  } else if (status == -13 || status == -8 || status == -9) {
    throw std::runtime_error("MUMPS: out of memory for the LU factors of K (" + std::to_string(rows_) +
                             " unknowns; INFOG(1) = " + std::to_string(status) +
                             "); use --geometric off (symmetric K, CHOLMOD) or a smaller packing");
  } else if (status < 0) {
    throw std::runtime_error("MUMPS factorisation failed (INFOG(1) = " + std::to_string(status) +
                             ", INFOG(2) = " + std::to_string(infog(id, 2)) + ")");
  }
}

MumpsFactor::~MumpsFactor() {
  mumps_->id.job = -2;
  dmumps_c(&mumps_->id);
}

Eigen::MatrixXd MumpsFactor::solve_all(const Eigen::MatrixXd& B, bool refine) const {
  Eigen::MatrixXd x = B;  // MUMPS overwrites the right-hand sides with the solution
  DMUMPS_STRUC_C& id = mumps_->id;
  icntl(id, 10) = refine ? 2 : 0;  // iterative refinement steps (refinement needs one column at a time)
  id.nrhs = static_cast<int>(x.cols());
  id.lrhs = rows_;
  id.rhs = x.data();
  id.job = 3;
  dmumps_c(&id);
  if (infog(id, 1) < 0) throw std::runtime_error("MUMPS solve failed (INFOG(1) = " + std::to_string(infog(id, 1)) + ")");
  return x;
}

Eigen::VectorXd MumpsFactor::solve(const Eigen::VectorXd& b) const { return solve_all(b, false); }

}  // namespace stiff
