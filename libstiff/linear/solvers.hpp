#pragma once
// Solves of K X = B with several right-hand sides. Direct, on one factorisation: CHOLMOD
// (symmetric positive definite; cholmod_factor.cpp), MUMPS (general; mumps_factor.cpp), UMFPACK on
// request (umfpack_factor.cpp), and Eigen's SimplicialLDLT / SparseLU as an independent cross-check
// (eigen_factor.cpp). Iterative, to a relative tolerance (iterative.cpp): preconditioned conjugate
// gradients (symmetric K), BiCGSTAB and restarted GMRES (any K). The choice among them and the
// names of the options: backend.cpp. Every solve reports what it cost and how good it is.
#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "libstiff/assembly/assembly.hpp"

namespace stiff {

// `iterative` is cg for a symmetric K, bicgstab otherwise (as `automatic` picks a direct one).
// `gamg`: PETSc's smoothed-aggregation multigrid with the particles' rigid-body motions as its
// near-null space, preconditioning CG (symmetric K) or GMRES (gamg.cpp; needs a build with PETSc).
enum class Backend { automatic, cholmod, mumps, umfpack, eigen, iterative, cg, bicgstab, gmres, gamg };
Backend parse_backend(const std::string& name);  // throws std::invalid_argument naming the value
std::string to_string(Backend b);
bool is_iterative(Backend b);

// Preconditioners of the iterative backends. `automatic` is block Jacobi (a particle's 6x6 block)
// for all three: on contact networks it beats point Jacobi, incomplete Cholesky and incomplete LUT
// in total time (ILUT's set-up alone costs more than a direct solve).
enum class Preconditioner { automatic, jacobi, block_jacobi, incomplete_cholesky, incomplete_lut };
Preconditioner parse_preconditioner(const std::string& name);
std::string to_string(Preconditioner p);

// K's unknowns grouped per particle, as multigrid wants them: each particle's 3 translations and 3
// (scaled) rotations form one block of 6, the pinned particle's missing translations padded by
// decoupled rows, and the 6 rigid-body motions of the packing in that numbering (prepare_system).
struct RigidBlocks {
  std::vector<int> blocked_index;  // unknown -> its row in the blocked numbering
  int blocked_size = 0;            // a multiple of 6
  std::vector<int> padded;         // blocked rows with no unknown
  Eigen::MatrixXd near_null;       // blocked_size x 6: 3 translations, 3 rotations (u = w x x, R theta = R w)
};

struct IterativeOptions {
  double tolerance = 1e-8;   // per column, ||K x - b||_2 / ||b||_2
  int max_iterations = 0;    // per column; 0: 2 n (Eigen's default)
  Preconditioner preconditioner = Preconditioner::automatic;
  // Block Jacobi: the first unknown of each diagonal block (increasing; a block ends where the
  // next starts). Empty: blocks of 3 unknowns.
  std::vector<int> block_starts;
  // Eigen's OpenMP threads for the sparse products during the solve (restored afterwards). One by
  // default: with other work on the cores, spinning OpenMP barriers slow CG by an order of
  // magnitude, and at these sizes one thread is as fast as two on idle cores.
  int threads = 1;
  int gmres_restart = 50;
  std::shared_ptr<const RigidBlocks> rigid_blocks;  // gamg: the particles' blocks (required)
  double ilut_drop_tolerance = 1e-4;  // incomplete LUT: drop entries below this (relative to the row)
  int ilut_fill_factor = 10;          // keep at most this many times the row's non-zeros
};

struct SolverReport {
  std::string backend;     // "cholmod", "mumps", "umfpack", "eigen"
  std::string method;      // e.g. "supernodal LL^T", "LU (unsymmetric strategy)"
  std::string ordering;    // fill-reducing ordering the backend chose
  double rcond = std::nan("");  // the backend's reciprocal condition estimate (NaN if none)
  double residual = std::nan("");  // max over columns ||K x - b||_inf / (||K||_inf ||x||_inf + ||b||_inf)
  bool failed = false;     // factorisation refused: not positive definite or exactly singular
  std::string problem;     // why, when failed
  double analyse_seconds = 0, factorise_seconds = 0, solve_seconds = 0;
  double check_seconds = 0;  // measuring `residual` after the solve
  double factor_nonzeros = 0;
  double flops = 0;        // factorisation flop count where the backend reports it
  // Iterative backends (direct ones leave these at their defaults).
  std::string preconditioner;
  double tolerance = std::nan("");          // asked for
  double relative_residual = std::nan("");  // achieved: max over columns ||K x - b||_2 / ||b||_2
  int iterations = 0;                       // max over columns
  std::vector<int> column_iterations;
  bool converged = true;                    // every column reached the tolerance within the cap
  int max_iterations = 0;                   // the cap used
};

struct Solution {
  Eigen::MatrixXd x;
  SolverReport report;
};

// Factors of a matrix kept for later solves: with the matrix itself, or as the preconditioner of
// systems near it (solve_near).
class Factor {
 public:
  virtual ~Factor() = default;
  virtual Eigen::VectorXd solve(const Eigen::VectorXd& b) const = 0;
  // Several right-hand sides; backends that stream their factors once for all override it.
  virtual Eigen::MatrixXd solve_block(const Eigen::MatrixXd& B) const {
    Eigen::MatrixXd X(B.rows(), B.cols());
    for (Eigen::Index k = 0; k < B.cols(); ++k) X.col(k) = solve(Eigen::VectorXd(B.col(k)));
    return X;
  }
  virtual int rows() const = 0;
};

// LU factors of K (UMFPACK, METIS ordering).
class LuFactor : public Factor {
 public:
  // Fills the report's analyse and factorise times, method, ordering, rcond, factor size and
  // flops; failed and problem when K is singular (a zero pivot). Throws when UMFPACK fails
  // otherwise (out of memory, with the estimate).
  LuFactor(const SparseMatrix& K, SolverReport& report);
  ~LuFactor() override;
  LuFactor(const LuFactor&) = delete;
  LuFactor& operator=(const LuFactor&) = delete;
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const override { return solve_all(b, false); }
  // Each column; `refine`: UMFPACK's iterative refinement (two steps) against K.
  Eigen::MatrixXd solve_all(const Eigen::MatrixXd& B, bool refine) const;
  int rows() const override { return static_cast<int>(K_.rows()); }

 private:
  SparseMatrix K_;  // refinement and UMFPACK's solve read K's arrays
  void* numeric_ = nullptr;
};

// LU factors of K (MUMPS, sequential multifrontal, METIS ordering; mumps_factor.cpp). The general
// backend: K's pattern is symmetric and MUMPS eliminates on that pattern's tree, so it factorises
// and solves these networks faster than UMFPACK, whose fronts grow with its unsymmetric pivoting.
class MumpsFactor : public Factor {
 public:
  // Fills the report as LuFactor does (no rcond: MUMPS counts pivots below 1e-13 ||K|| instead, and
  // any makes the report failed, "numerically singular"). Throws when MUMPS runs out of memory or
  // fails otherwise.
  MumpsFactor(const SparseMatrix& K, SolverReport& report);
  ~MumpsFactor() override;
  MumpsFactor(const MumpsFactor&) = delete;
  MumpsFactor& operator=(const MumpsFactor&) = delete;
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const override;
  // All columns in one solve; `refine`: two steps of iterative refinement against K.
  Eigen::MatrixXd solve_all(const Eigen::MatrixXd& B, bool refine) const;
  Eigen::MatrixXd solve_block(const Eigen::MatrixXd& B) const override { return solve_all(B, false); }
  int rows() const override { return rows_; }

 private:
  struct Mumps;
  std::unique_ptr<Mumps> mumps_;  // MUMPS's solve phase writes into its structure: hence the indirection
  int rows_ = 0;
};

// Cholesky factors LL^T of a symmetric K (CHOLMOD, supernodal, its default orderings), read from
// K's upper triangle.
class CholeskyFactor : public Factor {
 public:
  // Fills the report as LuFactor does; failed and problem when K is not positive definite (a
  // simplicial LDL^T would factorise an indefinite K without complaint: LL^T is always used).
  CholeskyFactor(const SparseMatrix& K, SolverReport& report);
  ~CholeskyFactor() override;
  CholeskyFactor(const CholeskyFactor&) = delete;
  CholeskyFactor& operator=(const CholeskyFactor&) = delete;
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const override;
  Eigen::MatrixXd solve_all(const Eigen::MatrixXd& B) const;  // all columns in one supernodal solve
  Eigen::MatrixXd solve_block(const Eigen::MatrixXd& B) const override { return solve_all(B); }
  int rows() const override { return rows_; }

 private:
  struct Cholmod;
  std::unique_ptr<Cholmod> cholmod_;
  int rows_ = 0;
};

// `symmetric` says K equals its transpose (CHOLMOD and Eigen's LDL^T read its upper triangle).
// Backend::automatic is CHOLMOD when symmetric, MUMPS otherwise. Asking CHOLMOD for a
// non-symmetric K throws std::invalid_argument.
// Iterative backends use `iterative`; asking cg for a non-symmetric K throws the same way.
// `keep`, when given, receives the factors if a direct backend of ours made them (CHOLMOD, MUMPS or
// UMFPACK), and is reset otherwise.
Solution solve(const SparseMatrix& K, const Eigen::MatrixXd& B, Backend backend, bool symmetric,
               const IterativeOptions& iterative = {}, std::shared_ptr<const Factor>* keep = nullptr);

// PETSc's GAMG-preconditioned CG (symmetric K) or GMRES (gamg.cpp), each column to options.tolerance.
// Throws std::runtime_error when the build has no PETSc or options.rigid_blocks is missing.
Solution solve_gamg(const SparseMatrix& K, const Eigen::MatrixXd& B, bool symmetric, const IterativeOptions& options);
bool gamg_available();  // built with PETSc

// The iterative backends (iterative.cpp); `backend` is cg, bicgstab or gmres.
Solution solve_iterative(const SparseMatrix& K, const Eigen::MatrixXd& B, Backend backend,
                         const IterativeOptions& options);

// Systems K_i x_i = b_i near the matrix whose factors are `base` (gmres_near.cpp): restarted
// GMRES preconditioned on the right by those factors, from the guesses x0_i, each to
// ||K_i x_i - b_i||_2 / ||b_i||_2 <= tolerance within its max_iterations. When K_i - base has rank r,
// GMRES reaches the answer within r + 1 iterations; a few contacts changing their slip state make r
// small, and each iteration costs a pair of triangular solves instead of a new factorisation. The
// systems run in lockstep, their preconditioner solves in one block (base.solve_block). Each report's
// method, iterations, relative_residual, converged and solve_seconds (its share) are filled.
struct NearbySystem {
  const SparseMatrix* K = nullptr;
  Eigen::VectorXd b, x0;
  int max_iterations = 0;
};
std::vector<Solution> solve_near(const std::vector<NearbySystem>& systems, const Factor& base, double tolerance,
                                 int restart);

// Normwise backward error of each column, the largest (see SolverReport::residual).
double backward_error(const SparseMatrix& K, const Eigen::MatrixXd& x, const Eigen::MatrixXd& B);

}  // namespace stiff
