// PETSc's GAMG as the preconditioner of the static solve (solvers.hpp). Plain aggregation (no
// prolongator smoothing): on these networks its set-up is ~8x cheaper than the smoothed one for a
// few more iterations, and the error of A falls far below the residual asked (bench/README.md).
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>

#include "libstiff/linear/solvers.hpp"
#include "libstiff/solve/stopwatch.hpp"

#ifdef GRANSTIFF_HAVE_PETSC
#include <petscksp.h>
#endif

namespace stiff {

#ifndef GRANSTIFF_HAVE_PETSC

bool gamg_available() { return false; }

Solution solve_gamg(const SparseMatrix&, const Eigen::MatrixXd&, bool, const IterativeOptions&) {
  throw std::runtime_error("solver: gamg needs PETSc, and this granstiff was built without it (install petsc-dev: "
                           "scripts/setup, and rebuild)");
}

#else

bool gamg_available() { return true; }

namespace {

void check(PetscErrorCode code, const char* what) {
  if (!code) return;
  const char* text = nullptr;
  PetscErrorMessage(code, &text, nullptr);
  throw std::runtime_error(std::string("gamg: PETSc failed in ") + what + ": " + (text ? text : "?") + " (error " +
                           std::to_string(code) + ")");
}

// PETSc (and MPI under it) started once, quietly, and stopped at exit.
void start_petsc() {
  static std::once_flag once;
  std::call_once(once, [] {
    check(PetscOptionsSetValue(nullptr, "-no_signal_handler", nullptr), "PetscOptionsSetValue");
    check(PetscInitializeNoArguments(), "PetscInitialize");
    PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
    std::atexit([] { PetscFinalize(); });
  });
}

// RAII for PETSc objects.
template <class T, PetscErrorCode (*destroy)(T*)>
struct Owned {
  T obj = nullptr;
  ~Owned() {
    if (obj) destroy(&obj);
  }
};

}  // namespace

Solution solve_gamg(const SparseMatrix& K, const Eigen::MatrixXd& B, bool symmetric, const IterativeOptions& opt) {
  if (!opt.rigid_blocks) throw std::runtime_error("solver: gamg needs the particles' blocks (prepare_system gives them)");
  const RigidBlocks& rb = *opt.rigid_blocks;
  if (static_cast<int>(rb.blocked_index.size()) != K.rows() || rb.blocked_size % 6 != 0)
    throw std::runtime_error("solver: gamg: the particles' blocks are not those of this K");
  start_petsc();
  Solution out;
  out.report.backend = "gamg";
  out.report.method = std::string(symmetric ? "CG" : "GMRES(100)") + " with PETSc GAMG (plain aggregation, rigid-body near-null space)";
  out.report.preconditioner = "gamg";
  out.report.tolerance = opt.tolerance;
  const PetscInt n = rb.blocked_size;
  const auto t0 = Clock::now();

  Owned<Mat, MatDestroy> A;
  check(MatCreate(PETSC_COMM_SELF, &A.obj), "MatCreate");
  check(MatSetSizes(A.obj, n, n, n, n), "MatSetSizes");
  check(MatSetType(A.obj, MATSEQAIJ), "MatSetType");
  check(MatSetBlockSize(A.obj, 6), "MatSetBlockSize");
  {
    std::vector<PetscInt> nnz(static_cast<std::size_t>(n), 1);
    for (int c = 0; c < K.outerSize(); ++c)
      for (SparseMatrix::InnerIterator it(K, c); it; ++it) ++nnz[static_cast<std::size_t>(rb.blocked_index[it.row()])];
    check(MatSeqAIJSetPreallocation(A.obj, 0, nnz.data()), "MatSeqAIJSetPreallocation");
  }
  double diagonal = 0;  // the padded rows get the mean diagonal entry: decoupled and well scaled
  for (int k = 0; k < K.rows(); ++k) diagonal += K.coeff(k, k);
  diagonal /= static_cast<double>(std::max<Eigen::Index>(1, K.rows()));
  for (int c = 0; c < K.outerSize(); ++c)
    for (SparseMatrix::InnerIterator it(K, c); it; ++it)
      check(MatSetValue(A.obj, rb.blocked_index[it.row()], rb.blocked_index[c], it.value(), INSERT_VALUES), "MatSetValue");
  for (int r : rb.padded) check(MatSetValue(A.obj, r, r, diagonal, INSERT_VALUES), "MatSetValue");
  check(MatAssemblyBegin(A.obj, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
  check(MatAssemblyEnd(A.obj, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  if (symmetric) check(MatSetOption(A.obj, MAT_SYMMETRIC, PETSC_TRUE), "MatSetOption");

  // The near-null space, orthonormalised (GAMG's requirement).
  std::vector<Vec> nulls(6, nullptr);
  Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(rb.near_null).householderQ() *
                      Eigen::MatrixXd::Identity(n, 6);
  for (int v = 0; v < 6; ++v) {
    check(VecCreateSeq(PETSC_COMM_SELF, n, &nulls[v]), "VecCreateSeq");
    PetscScalar* x = nullptr;
    check(VecGetArray(nulls[v], &x), "VecGetArray");
    for (PetscInt i = 0; i < n; ++i) x[i] = Q(i, v);
    check(VecRestoreArray(nulls[v], &x), "VecRestoreArray");
  }
  Owned<MatNullSpace, MatNullSpaceDestroy> near;
  check(MatNullSpaceCreate(PETSC_COMM_SELF, PETSC_FALSE, 6, nulls.data(), &near.obj), "MatNullSpaceCreate");
  for (Vec& v : nulls) VecDestroy(&v);
  check(MatSetNearNullSpace(A.obj, near.obj), "MatSetNearNullSpace");

  Owned<KSP, KSPDestroy> ksp;
  check(KSPCreate(PETSC_COMM_SELF, &ksp.obj), "KSPCreate");
  check(KSPSetOperators(ksp.obj, A.obj, A.obj), "KSPSetOperators");
  check(KSPSetType(ksp.obj, symmetric ? KSPCG : KSPGMRES), "KSPSetType");
  if (!symmetric) check(KSPGMRESSetRestart(ksp.obj, 100), "KSPGMRESSetRestart");
  // The tolerance is on the true residual ||K x - b|| / ||b||, as for the other iterative backends:
  // CG monitors the unpreconditioned norm, GMRES is preconditioned on the right.
  if (symmetric) check(KSPSetNormType(ksp.obj, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
  else check(KSPSetPCSide(ksp.obj, PC_RIGHT), "KSPSetPCSide");
  PC pc = nullptr;
  check(KSPGetPC(ksp.obj, &pc), "KSPGetPC");
  check(PCSetType(pc, PCGAMG), "PCSetType");
  check(PCGAMGSetNSmooths(pc, 0), "PCGAMGSetNSmooths");
  PetscReal threshold[1] = {0.02};
  check(PCGAMGSetThreshold(pc, threshold, 1), "PCGAMGSetThreshold");
  const int cap = opt.max_iterations > 0 ? opt.max_iterations : 2000;
  out.report.max_iterations = cap;
  check(KSPSetTolerances(ksp.obj, opt.tolerance, 0.0, PETSC_DEFAULT, cap), "KSPSetTolerances");
  check(KSPSetUp(ksp.obj), "KSPSetUp (the multigrid hierarchy)");
  out.report.factorise_seconds = seconds_since(t0);  // the set-up, as a factorisation is for a direct solve

  const auto t1 = Clock::now();
  Owned<Vec, VecDestroy> b, x;
  check(VecCreateSeq(PETSC_COMM_SELF, n, &b.obj), "VecCreateSeq");
  check(VecDuplicate(b.obj, &x.obj), "VecDuplicate");
  out.x = Eigen::MatrixXd::Zero(K.rows(), B.cols());
  out.report.relative_residual = 0;
  for (Eigen::Index m = 0; m < B.cols(); ++m) {
    PetscScalar* bb = nullptr;
    check(VecGetArray(b.obj, &bb), "VecGetArray");
    for (PetscInt i = 0; i < n; ++i) bb[i] = 0;
    for (int i = 0; i < K.rows(); ++i) bb[rb.blocked_index[static_cast<std::size_t>(i)]] = B(i, m);
    check(VecRestoreArray(b.obj, &bb), "VecRestoreArray");
    if (B.col(m).norm() == 0) {
      out.report.column_iterations.push_back(0);
      continue;
    }
    check(KSPSolve(ksp.obj, b.obj, x.obj), "KSPSolve");
    PetscInt its = 0;
    check(KSPGetIterationNumber(ksp.obj, &its), "KSPGetIterationNumber");
    KSPConvergedReason reason;
    check(KSPGetConvergedReason(ksp.obj, &reason), "KSPGetConvergedReason");
    const PetscScalar* xx = nullptr;
    check(VecGetArrayRead(x.obj, &xx), "VecGetArrayRead");
    for (int i = 0; i < K.rows(); ++i) out.x(i, m) = xx[rb.blocked_index[static_cast<std::size_t>(i)]];
    check(VecRestoreArrayRead(x.obj, &xx), "VecRestoreArrayRead");
    out.report.column_iterations.push_back(static_cast<int>(its));
    out.report.iterations = std::max(out.report.iterations, static_cast<int>(its));
    const double rel = (K * out.x.col(m) - B.col(m)).norm() / B.col(m).norm();
    out.report.relative_residual = std::max(out.report.relative_residual, rel);
    if (reason < 0 || !(rel <= 1.01 * opt.tolerance)) out.report.converged = false;
  }
  out.report.solve_seconds = seconds_since(t1);
  return out;
}

#endif

}  // namespace stiff
