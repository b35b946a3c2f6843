#include "libstiff/network/floppy.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace stiff {

namespace {

// The particle's unknowns (translation first, then rotation) and their unit factors w: the
// scaled unknown is x / w, so rotations are measured as length * theta.
struct Block {
  std::vector<int> index;
  std::vector<double> w;
  int n_translation = 0;
};

Block block_of(const DofMap& dofs, std::size_t p, double length) {
  Block b;
  if (dofs.translation[p] >= 0) {
    for (int a = 0; a < 3; ++a) b.index.push_back(dofs.translation[p] + a), b.w.push_back(1.0);
    b.n_translation = 3;
  }
  if (dofs.rotations && dofs.rotation[p] >= 0)
    for (int a = 0; a < 3; ++a) b.index.push_back(dofs.rotation[p] + a), b.w.push_back(1.0 / length);
  return b;
}

// The scaled unit vector of a mode on its particle's block.
Eigen::VectorXd scaled_mode(const FloppyMode& m, const Block& b, double length) {
  Eigen::VectorXd v(static_cast<int>(b.index.size()));
  for (int a = 0; a < b.n_translation; ++a) v[a] = m.translation[a];
  for (int a = b.n_translation; a < v.size(); ++a) v[a] = length * m.axis[a - b.n_translation];
  return v.normalized();
}

// The particle's largest diagonal entry in scaled units.
double block_scale(const SparseMatrix& K, const Block& b) {
  double s = 0;
  for (std::size_t a = 0; a < b.index.size(); ++a)
    s = std::max(s, b.w[a] * b.w[a] * std::abs(K.coeff(b.index[a], b.index[a])));
  return s;
}

}  // namespace

std::vector<FloppyMode> find_spin_modes(const SparseMatrix& K, const Eigen::MatrixXd& load, const DofMap& dofs,
                                        double length, double tolerance) {
  std::vector<FloppyMode> modes;
  // Row scaling of K and the load: rotation rows are torques, divided by `length`.
  Eigen::VectorXd d = Eigen::VectorXd::Ones(K.rows());
  for (std::size_t p = 0; p < dofs.rotation.size(); ++p)
    if (dofs.rotation[p] >= 0) d.segment<3>(dofs.rotation[p]).setConstant(1.0 / length);
  const double load_scale = load.size() ? (d.asDiagonal() * load).cwiseAbs().maxCoeff() : 0.0;
  std::vector<int> slot(static_cast<std::size_t>(K.rows()), -1);  // row -> row of C, -1 when not used
  std::vector<int> rows;
  for (std::size_t p = 0; p < dofs.rotation.size(); ++p) {
    const Block b = block_of(dofs, p, length);
    const int k = static_cast<int>(b.index.size());
    if (k == 0) continue;  // a rattler, or the pinned particle of a network without rotations
    // The particle's scaled columns, densely on the rows they touch; their singular values
    // (not the eigenvalues of their Gram matrix, which would square the round-off and hide a
    // mode like the rotation about a chord behind an error of sqrt(eps) |K|).
    rows.clear();
    for (int a = 0; a < k; ++a)
      for (SparseMatrix::InnerIterator it(K, b.index[a]); it; ++it)
        if (slot[it.row()] < 0) slot[it.row()] = static_cast<int>(rows.size()), rows.push_back(static_cast<int>(it.row()));
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(static_cast<int>(rows.size()), k);
    for (int a = 0; a < k; ++a)
      for (SparseMatrix::InnerIterator it(K, b.index[a]); it; ++it) C(slot[it.row()], a) = d[it.row()] * it.value() * b.w[a];
    for (int r : rows) slot[r] = -1;
    const double scale = block_scale(K, b);
    if (C.rows() < k) C.conservativeResizeLike(Eigen::MatrixXd::Zero(k, k));  // fewer rows than unknowns: padded
    // Most particles are plainly held: the eigenvalues of the Gram matrix (accurate to about
    // eps |C|^2) rule a mode out cheaply; only the doubtful ones get the SVD.
    // First a Cholesky of G - t I, t = (tolerance s)^2 + 1e-12 tr G >= the eigenvalue test's
    // threshold (tr G >= the largest eigenvalue): if it succeeds, the smallest eigenvalue exceeds
    // t and the particle is ruled out for a tenth of the cost; the eigenvalues decide otherwise.
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
    const Small G = C.transpose() * C;
    const double threshold = std::pow(tolerance * scale, 2);
    const Eigen::LLT<Small> held(G - (threshold + 1e-12 * G.trace()) * Small::Identity(k, k));
    if (held.info() == Eigen::Success) continue;
    const auto gram = Eigen::SelfAdjointEigenSolver<Small>(G, Eigen::EigenvaluesOnly).eigenvalues();
    if (gram[0] > threshold + 1e-12 * gram[k - 1]) continue;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(C, Eigen::ComputeFullV);
    for (int e = 0; e < k; ++e) {
      if (!(svd.singularValues()[e] <= tolerance * scale)) continue;
      const Eigen::VectorXd v = svd.matrixV().col(e);
      FloppyMode m;
      m.particle = static_cast<std::int32_t>(p);
      const Vec3 theta = k > b.n_translation ? Vec3(v.tail<3>() / length) : Vec3::Zero();  // physical spin
      const Vec3 u = b.n_translation ? Vec3(v.head<3>()) : Vec3::Zero();
      if (theta.norm() * length > 1e-12) {
        // Fix the sign so that the axis is reported the same way whatever the SVD gives.
        Eigen::Index largest = 0;
        theta.cwiseAbs().maxCoeff(&largest);
        const double sign = theta[largest] < 0 ? -1.0 : 1.0;
        m.axis = sign * theta / theta.norm();
        m.translation = sign * u / theta.norm();
      } else {
        m.translation = u.normalized();
      }
      const Eigen::VectorXd vs = scaled_mode(m, b, length);
      for (int c = 0; c < load.cols(); ++c) {
        double proj = 0;
        for (int a = 0; a < k; ++a) proj += vs[a] * d[b.index[a]] * load(b.index[a], c);
        m.load_projection = std::max(m.load_projection, std::abs(proj) / (load_scale > 0 ? load_scale : 1.0));
      }
      m.excited = m.load_projection > 1e-9;
      modes.push_back(m);
    }
  }
  return modes;
}

void tether_spin_modes(SparseMatrix& K, const DofMap& dofs, std::vector<FloppyMode>& modes, double length) {
  for (FloppyMode& m : modes) {
    const Block b = block_of(dofs, static_cast<std::size_t>(m.particle), length);
    double scale = block_scale(K, b);
    if (!(scale > 0)) scale = 1.0;
    m.tether = scale;
    const Eigen::VectorXd v = scaled_mode(m, b, length);
    // K_scaled += scale v v^T, K_scaled = W K W on the block.
    for (std::size_t a = 0; a < b.index.size(); ++a)
      for (std::size_t c = 0; c < b.index.size(); ++c)
        K.coeffRef(b.index[a], b.index[c]) += scale * v[a] * v[c] / (b.w[a] * b.w[c]);
  }
  K.makeCompressed();
}

void measure_mode_excitation(std::vector<FloppyMode>& modes, const DofMap& dofs, const Eigen::MatrixXd& x,
                             const Eigen::MatrixXd& load, double length, const Eigen::MatrixXd* tethered_residual) {
  double load_scale = 0;
  for (std::size_t p = 0; p < dofs.rotation.size(); ++p)
    for (std::int32_t first : {dofs.translation[p], dofs.rotation[p]})
      if (first >= 0) {
        const double d = first == dofs.rotation[p] ? 1.0 / length : 1.0;
        load_scale = std::max(load_scale, d * load.middleRows(first, 3).cwiseAbs().maxCoeff());
      }
  for (FloppyMode& m : modes) {
    const Block b = block_of(dofs, static_cast<std::size_t>(m.particle), length);
    const Eigen::VectorXd v = scaled_mode(m, b, length);
    m.load_projection = 0;
    double uncertainty = 0;
    const double scale = load_scale > 0 ? load_scale : 1.0;
    for (int c = 0; c < x.cols(); ++c) {
      double vx = 0, vr = 0;  // v . x in scaled unknowns (x / w); v . r
      for (std::size_t a = 0; a < b.index.size(); ++a) {
        vx += v[a] * x(b.index[a], c) / b.w[a];
        if (tethered_residual) vr += v[a] * (*tethered_residual)(b.index[a], c);
      }
      m.load_projection = std::max(m.load_projection, m.tether * std::abs(vx) / scale);
      uncertainty = std::max(uncertainty, 2 * std::abs(vr) / scale);
    }
    m.excited = !(m.load_projection <= 1e-9 + uncertainty);
  }
}

}  // namespace stiff
