#include "libstiff/tensor/transverse_isotropy.hpp"

#include <vector>

namespace stiff {

namespace {

// Basis tensor of one constant: 1 on the listed (I, J) component slots, with `w1212` on (12)(12).
Matrix6 basis(std::initializer_list<std::pair<int, int>> slots, double w1212) {
  Matrix6 b = Matrix6::Zero();
  for (auto [I, J] : slots) b(I, J) = 1.0;
  b(5, 5) += w1212;
  return b;
}

double inner(const Matrix6& a, const Matrix6& b) { return to_mandel(a).cwiseProduct(to_mandel(b)).sum(); }

}  // namespace

TransverseIsotropy closest_transversely_isotropic(const Matrix6& A, bool major) {
  // Voigt slots: 0=11, 1=22, 2=33, 3=23, 4=13, 5=12.
  std::vector<Matrix6> B;
  B.push_back(basis({{0, 0}, {1, 1}}, 0.5));   // A1111, with A1212 += A1111/2
  B.push_back(basis({{2, 2}}, 0.0));           // A3333
  B.push_back(basis({{0, 1}, {1, 0}}, -0.5));  // A1122, with A1212 -= A1122/2
  if (major) {
    B.push_back(basis({{0, 2}, {1, 2}, {2, 0}, {2, 1}}, 0.0));  // A1133 = A3311
  } else {
    B.push_back(basis({{0, 2}, {1, 2}}, 0.0));  // A1133 = A2233
    B.push_back(basis({{2, 0}, {2, 1}}, 0.0));  // A3311 = A3322
  }
  B.push_back(basis({{3, 3}, {4, 4}}, 0.0));  // A2323 = A1313
  const int n = static_cast<int>(B.size());
  Eigen::MatrixXd G(n, n);
  Eigen::VectorXd rhs(n);
  for (int a = 0; a < n; ++a) {
    rhs[a] = inner(B[a], A);
    for (int b = 0; b < n; ++b) G(a, b) = inner(B[a], B[b]);
  }
  const Eigen::VectorXd c = G.ldlt().solve(rhs);
  TransverseIsotropy ti;
  ti.major_symmetric = major;
  for (int a = 0; a < n; ++a) ti.closest += c[a] * B[a];
  ti.A1111 = c[0];
  ti.A3333 = c[1];
  ti.A1122 = c[2];
  ti.A1133 = c[3];
  ti.A3311 = major ? c[3] : c[4];
  ti.A2323 = c[n - 1];
  ti.A1212 = 0.5 * (ti.A1111 - ti.A1122);
  const double norm = frobenius_norm(A);
  ti.distance = norm > 0 ? frobenius_norm(A - ti.closest) / norm : 0.0;
  return ti;
}

EngineeringConstants engineering_constants(const Matrix6& A) {
  // With engineering shear strains gamma = 2 eps, d sigma_I = A_(I)(J) gamma_J for shear J.
  const Matrix6 S = A.inverse();
  EngineeringConstants e;
  e.E_h = 1.0 / S(0, 0);
  e.E_v = 1.0 / S(2, 2);
  e.nu_hh = -S(1, 0) / S(0, 0);
  e.nu_hv = -S(2, 0) / S(0, 0);
  e.nu_vh = -S(0, 2) / S(2, 2);
  e.G_vh = 1.0 / S(3, 3);
  e.G_hh = 1.0 / S(5, 5);
  return e;
}

}  // namespace stiff
