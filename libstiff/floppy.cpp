#include "libstiff/floppy.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace stiff {

namespace {
// The particle's largest rotational diagonal entry: the scale of its spin stiffness.
double spin_scale(const SparseMatrix& K, std::int32_t r0) {
  double s = 0;
  for (int b = 0; b < 3; ++b) s = std::max(s, std::abs(K.coeff(r0 + b, r0 + b)));
  return s;
}
}  // namespace

std::vector<FloppyMode> find_spin_modes(const SparseMatrix& K, const Eigen::MatrixXd& load, const DofMap& dofs,
                                        double tolerance) {
  std::vector<FloppyMode> modes;
  if (!dofs.rotations) return modes;
  const double load_scale = load.size() ? load.cwiseAbs().maxCoeff() : 0.0;
  for (std::size_t p = 0; p < dofs.rotation.size(); ++p) {
    const std::int32_t r0 = dofs.rotation[p];
    if (r0 < 0) continue;
    // Gram matrix of the particle's three spin columns (K is column-major).
    Mat3 G = Mat3::Zero();
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) {
        G(a, b) = K.col(r0 + a).dot(K.col(r0 + b));
        G(b, a) = G(a, b);
      }
    const double scale = spin_scale(K, r0);
    Eigen::SelfAdjointEigenSolver<Mat3> eig(G);
    for (int k = 0; k < 3; ++k) {
      if (!(eig.eigenvalues()[k] <= std::pow(tolerance * scale, 2))) continue;
      FloppyMode m;
      m.particle = static_cast<std::int32_t>(p);
      m.axis = eig.eigenvectors().col(k).normalized();
      for (int c = 0; c < load.cols(); ++c)
        m.load_projection = std::max(m.load_projection,
                                     std::abs(m.axis.dot(load.block<3, 1>(r0, c))) / (load_scale > 0 ? load_scale : 1.0));
      m.excited = m.load_projection > 1e-9;
      modes.push_back(m);
    }
  }
  return modes;
}

void tether_spin_modes(SparseMatrix& K, const DofMap& dofs, const std::vector<FloppyMode>& modes) {
  for (const FloppyMode& m : modes) {
    const std::int32_t r0 = dofs.rotation[m.particle];
    double scale = spin_scale(K, r0);
    if (!(scale > 0)) scale = 1.0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) K.coeffRef(r0 + a, r0 + b) += scale * m.axis[a] * m.axis[b];
  }
  K.makeCompressed();
}

}  // namespace stiff
