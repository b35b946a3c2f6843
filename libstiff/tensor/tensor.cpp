#include "libstiff/tensor/tensor.hpp"

#include <cmath>

#include "libstiff/tensor/voigt.hpp"

namespace stiff {

Tensor4 to_tensor(const Matrix6& a) {
  Tensor4 t{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) t[tensor_index(i, j, k, l)] = a(voigt_index(i, j), voigt_index(k, l));
  return t;
}

Matrix6 to_components(const Tensor4& t) {
  Matrix6 a;
  for (int I = 0; I < 6; ++I)
    for (int J = 0; J < 6; ++J)
      a(I, J) = t[tensor_index(voigt_pairs[I][0], voigt_pairs[I][1], voigt_pairs[J][0], voigt_pairs[J][1])];
  return a;
}

Matrix6 to_mandel(const Matrix6& a) {
  Eigen::Matrix<double, 6, 1> w;
  w << 1, 1, 1, std::sqrt(2.0), std::sqrt(2.0), std::sqrt(2.0);
  return w.asDiagonal() * a * w.asDiagonal();
}

double frobenius_norm(const Matrix6& a) { return to_mandel(a).norm(); }

double major_symmetry_defect(const Matrix6& a) {
  const Matrix6 m = to_mandel(a);
  const double n = m.norm();
  return n > 0 ? (m - m.transpose()).norm() / n : 0.0;
}

Matrix6 rotate(const Matrix6& a, const Mat3& Q) {
  const Tensor4 t = to_tensor(a);
  Tensor4 r{};
  // Four successive single-index contractions: 4 x 81 x 3 operations.
  Tensor4 tmp = t;
  for (int slot = 0; slot < 4; ++slot) {
    Tensor4 next{};
    for (int idx = 0; idx < 81; ++idx) {
      int ijkl[4] = {idx / 27, (idx / 9) % 3, (idx / 3) % 3, idx % 3};
      const int target = ijkl[slot];
      double s = 0;
      for (int b = 0; b < 3; ++b) {
        ijkl[slot] = b;
        s += Q(target, b) * tmp[tensor_index(ijkl[0], ijkl[1], ijkl[2], ijkl[3])];
      }
      next[idx] = s;
    }
    tmp = next;
  }
  r = tmp;
  return to_components(r);
}

double bulk_modulus(const Matrix6& a) { return a.topLeftCorner<3, 3>().sum() / 9.0; }

double shear_modulus(const Matrix6& a) {
  const Tensor4 t = to_tensor(a);
  double ijij = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ijij += t[tensor_index(i, j, i, j)];
  return (ijij - a.topLeftCorner<3, 3>().sum() / 3.0) / 10.0;
}

double reuss_bulk_bound(const ContactNetwork& net, const std::vector<std::uint8_t>& active) {
  Mat3 sigma = Mat3::Zero();
  double compliance = 0;
  for (std::size_t c = 0; c < net.n_contacts(); ++c) {
    if (!active.empty() && !active[c]) continue;
    sigma -= net.contact_force(c) * net.branch[c].transpose();
    compliance += net.normal_force[c] * net.normal_force[c] / net.normal_stiffness[c];
    if (net.tangential_stiffness[c] > 0) compliance += net.tangential_force[c].squaredNorm() / net.tangential_stiffness[c];
  }
  const double V = net.volume();
  const double p = -sigma.trace() / (3.0 * V);
  return compliance > 0 ? V * p * p / compliance : 0.0;
}

}  // namespace stiff
