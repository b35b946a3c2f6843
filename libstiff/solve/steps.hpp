#pragma once
// The steps static_solve directs (static_solve.cpp), for the files that do them: the six strain
// columns solved on a prepared system (strain_columns.cpp), the consistent sliding solve
// (active_set.cpp), the tensor and the network's stress (tangent.cpp), the verdict (verdict.cpp).
#include <memory>
#include <string>
#include <vector>

#include "libstiff/solve/prepared_system.hpp"

namespace stiff {

// Eigen 3.4's SparseMatrix has no move assignment: K is swapped across, not copied.
inline void move_assembly(Assembly& from, Assembly& to) {
  SparseMatrix K;
  K.swap(from.K);
  to = std::move(from);
  to.K.swap(K);
}

// --- factor or iterate (strain_columns.cpp) ----------------------------------------------------

struct ColumnsSolved {
  Assembly assembly;
  Eigen::MatrixXd X;  // K X = L, so q = -X
  std::vector<FloppyMode> modes;
  SolverReport report;
  bool singular = false;
  double tether = 0;
  double residual = 0;  // max over columns ||K x - L|| / ||L|| of the untethered K
  double solver_residual = 0;  // the same of the tethered system: what an iterative solve leaves
  bool converged = true;       // the iterative solver reached its tolerance
  std::vector<std::string> warnings;
};

// All six columns of sys, directly (or iteratively with an iterative backend), with the fallbacks
// of a K the first backend refuses: LU for a regular indefinite one, a global tether for a singular
// one. `keep` receives the LU (or Cholesky) factors when a direct backend solved the system.
ColumnsSolved solve_columns(PreparedSystem& sys, const DofMap& dofs, const SolveOptions& options, Timings& timings,
                            std::shared_ptr<const Factor>* keep = nullptr);

// What the solve tells the result: asymmetry, floppy modes, tethers, residual, the backend's report
// and warnings.
void report_solve(const ColumnsSolved& solved, StaticSolveResult& R);

// The checks after a solve of the columns `cols` of sys (x: the scaled solution of those
// columns): tethers' forces, the untethered residual, the solver's own residual.
void check_solution(const DofMap& dofs, const PreparedSystem& sys, const std::vector<int>& cols,
                    const Eigen::MatrixXd& x, bool inexact, ColumnsSolved& out);

// --- active set (active_set.cpp) ---------------------------------------------------------------

// Plastic multiplier rates of the candidates (contacts at the cap) for column m's increment q,
// and the consistency counts against the assumed states; `violators`, when given, receives the
// contacts whose assumed state disagrees with the increment.
ColumnConsistency check_column(const ContactNetwork& network, const DofMap& dofs, const RattlerRemoval& rattlers,
                               const std::vector<std::uint8_t>& candidate, const std::vector<ContactState>& states,
                               const Eigen::VectorXd& q, int m, double probe_strain, double sign,
                               std::vector<std::size_t>* violators);

// How far the solves can be trusted, over every solve the result took.
struct SolveQuality {
  double solver_residual = 0;  // the largest residual the solvers themselves left (ColumnsSolved)
  bool converged = true;       // every solve reached its tolerance
};

// Sliding contacts: the consistency of each column's assumed slip states with its increment and,
// with options.consistent, the active-set iteration that re-solves the columns until they agree.
// `solved` and `base` are the first solve and its factors (when kept), `D` the system's scaling.
// Updates R's columns (A, A_affine, fluctuations), residual, consistency and warnings.
void settle_active_set(const ContactNetwork& network, const NetworkSetup& setup, const SolveOptions& options,
                       const ColumnsSolved& solved, const std::shared_ptr<const Factor>& base,
                       const Eigen::VectorXd& D, StaticSolveResult& R, SolveQuality& quality);

// --- tensor (tangent.cpp) ----------------------------------------------------------------------

// A = S_E - S_q X from the solved columns X (K X = L), and what goes with it into R.
void take_tangent(const ColumnsSolved& solved, const DofMap& dofs, StaticSolveResult& R);

// Column m of A from a solve of that column alone.
Eigen::Matrix<double, 6, 1> tangent_column(const Assembly& assembly, const Eigen::MatrixXd& X, int m);

// The network's state: Love-Weber stress of the active contacts, pressure, force balance, normal
// stiffness range, Reuss bound of the bulk modulus.
void network_stress(const ContactNetwork& network, const RattlerRemoval& rattlers, StaticSolveResult& R);

// --- verdict (verdict.cpp) ---------------------------------------------------------------------

// R.tether_share and R.soft_mode_share from the fluctuations (D: the system's scaling, `stiffness`:
// its mean diagonal entry, `volume`: the cell's).
void measure_soft_shares(const Eigen::VectorXd& D, double stiffness, double volume, StaticSolveResult& R);

// Whether A is determined (R.defined), and the warnings about the network's state ahead of those
// the solves gave.
void give_verdict(const SolveQuality& quality, StaticSolveResult& R);

// Scientific notation with 3 digits, for the warnings.
std::string sci(double v);

}  // namespace stiff
