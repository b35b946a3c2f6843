#pragma once
// A CHOLMOD view of Eigen's compressed column arrays (no copy), for libstiff's own CHOLMOD calls
// and for the benchmarks' bare ones. Needs SuiteSparse's headers on the include path.
extern "C" {
#include <cholmod.h>
}

#include "libstiff/assembly/assembly.hpp"

namespace stiff {

// stype 1: CHOLMOD reads the upper triangle (a symmetric K); 0: the whole (unsymmetric) matrix.
inline cholmod_sparse cholmod_view(const SparseMatrix& K, int stype) {
  cholmod_sparse A{};
  A.nrow = static_cast<size_t>(K.rows());
  A.ncol = static_cast<size_t>(K.cols());
  A.nzmax = static_cast<size_t>(K.nonZeros());
  A.p = const_cast<int*>(K.outerIndexPtr());
  A.i = const_cast<int*>(K.innerIndexPtr());
  A.x = const_cast<double*>(K.valuePtr());
  A.stype = stype;
  A.itype = CHOLMOD_INT;
  A.xtype = CHOLMOD_REAL;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
  return A;
}

// A CHOLMOD view of a dense column-major matrix (no copy).
inline cholmod_dense cholmod_view(Eigen::MatrixXd& B) {
  cholmod_dense b{};
  b.nrow = static_cast<size_t>(B.rows());
  b.ncol = static_cast<size_t>(B.cols());
  b.nzmax = b.nrow * b.ncol;
  b.d = b.nrow;
  b.x = B.data();
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  return b;
}

}  // namespace stiff
