#include "libstiff/theory/pair_system.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "libstiff/tensor/voigt.hpp"

namespace stiff {

namespace {

// The consistency check's tie, relative to K_T |dl|, as the static solve's: a multiplier within it
// of zero counts as admissible either way.
constexpr double multiplier_tie = 1e-6;

using LocalMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12>;
using LocalLoad = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, 12, 6>;

}  // namespace

PairSystem build_pair_system(const ContactNetwork& net, const SolveOptions& opt) {
  PairSystem S;
  S.network = &net;
  S.rotations = net.rotations();
  S.geometric = opt.geometric;
  S.backbone = remove_rattlers(net);
  const std::size_t nc = net.n_contacts(), np = net.n_particles();
  const auto& active = S.backbone.active_contact;
  S.state.assign(nc, ContactState::sticking);
  if (opt.contacts == ContactMode::sliding && opt.direction == Direction::loading)
    for (std::size_t c = 0; c < nc; ++c)
      if (active[c] && net.sliding[c] && net.tangential_stiffness[c] > 0 && net.tangential_force[c].squaredNorm() > 0)
        S.state[c] = ContactState::sliding, ++S.n_sliding;

  S.element.resize(nc);
#pragma omp parallel for schedule(static)
  for (std::int64_t c = 0; c < static_cast<std::int64_t>(nc); ++c)
    S.element[c] = active[c] ? contact_element(net, c, S.state[c], S.geometric) : PairElement::zero();

  // Per particle, its contacts in contact order, so that D_P and L_P are summed as assemble() sums them.
  std::vector<std::int32_t> start(np + 1, 0);
  for (std::size_t c = 0; c < nc; ++c)
    if (active[c]) ++start[net.first[c] + 1], ++start[net.second[c] + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::int32_t> incident(start[np]), fill(start.begin(), start.end() - 1);
  for (std::size_t c = 0; c < nc; ++c)
    if (active[c]) {
      incident[fill[net.first[c]]++] = static_cast<std::int32_t>(2 * c);
      incident[fill[net.second[c]]++] = static_cast<std::int32_t>(2 * c + 1);
    }
  S.diagonal.assign(np, Matrix6::Zero());
  S.load.assign(np, Matrix6::Zero());
#pragma omp parallel for schedule(static)
  for (std::int64_t p = 0; p < static_cast<std::int64_t>(np); ++p)
    for (std::int32_t k = start[p]; k < start[p + 1]; ++k) {
      const std::int32_t c = incident[k] / 2, side = 6 * (incident[k] % 2);
      const PairElement& e = S.element[c];
      if (net.first[c] == net.second[c]) {  // its own image: both ends are this particle
        S.diagonal[p] += e.K.block<6, 6>(0, 0) + e.K.block<6, 6>(0, 6) + e.K.block<6, 6>(6, 0) + e.K.block<6, 6>(6, 6);
        S.load[p] += e.load.block<6, 6>(0, 0) + e.load.block<6, 6>(6, 0);
        ++k;  // listed twice
        continue;
      }
      S.diagonal[p] += e.K.block<6, 6>(side, side);
      S.load[p] += e.load.block<6, 6>(side, 0);
    }

  // Groups of contacts joining the same two particles.
  std::vector<std::int32_t> order;
  for (std::size_t c = 0; c < nc; ++c)
    if (active[c]) order.push_back(static_cast<std::int32_t>(c));
  auto key = [&](std::int32_t c) { return std::minmax(net.first[c], net.second[c]); };
  std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) { return key(a) < key(b); });
  S.group.assign(nc, -1);
  S.group_members = order;
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (k == 0 || key(order[k]) != key(order[k - 1])) S.group_start.push_back(static_cast<std::int32_t>(k));
    S.group[order[k]] = static_cast<std::int32_t>(S.group_start.size() - 1);
  }
  S.group_start.push_back(static_cast<std::int32_t>(order.size()));

  // A^V, with the volume term of the prestress: d sigma gains -sigma tr(eps).
  Mat3 sigma = Mat3::Zero();
  for (std::size_t c = 0; c < nc; ++c)
    if (active[c]) {
      S.affine += S.element[c].stress_strain;
      if (S.geometric) sigma -= net.contact_force(c) * net.branch[c].transpose() / net.volume();
    }
  if (S.geometric) {
    const Eigen::Matrix<double, 6, 1> s = voigt_of_symmetric_part(sigma);
    for (int m = 0; m < 3; ++m) S.volume_term.col(m) = -s;
    S.affine += S.volume_term;
  }
  return S;
}

PairProblem network_pair_problem(const PairSystem& S, std::size_t c) {
  const ContactNetwork& net = *S.network;
  const std::int32_t A = net.first[c], B = net.second[c];
  PairProblem P;
  P.K.block<6, 6>(0, 0) = S.diagonal[A];
  P.K.block<6, 6>(6, 6) = S.diagonal[B];
  P.load.block<6, 6>(0, 0) = S.load[A];
  P.load.block<6, 6>(6, 0) = S.load[B];
  if (A == B) return P;
  const std::int32_t g = S.group[c];
  for (std::int32_t k = S.group_start[g]; k < S.group_start[g + 1]; ++k) {
    const std::int32_t o = S.group_members[k];
    const Matrix12& Ko = S.element[o].K;
    const bool same = net.first[o] == A;  // else it joins B to A
    P.K.block<6, 6>(0, 6) += same ? Ko.block<6, 6>(0, 6) : Ko.block<6, 6>(6, 0);
    P.K.block<6, 6>(6, 0) += same ? Ko.block<6, 6>(6, 0) : Ko.block<6, 6>(0, 6);
  }
  return P;
}

namespace {

// q = -K^-1 L for a local system of fixed size n, after symmetric diagonal scaling (so that spins and
// translations, whose stiffnesses differ by R^2, pivot on one scale). LU with partial pivoting; when a
// scaled pivot falls below 1e-12 of the largest (a free spin), the SVD pseudo-inverse instead.
// Gaussian elimination with partial pivoting on K x = b in place (K n x n, n <= 12, six right-hand
// sides); false, with K and x spoilt, when a pivot falls below 1e-12 of the largest column norm.
template <typename Matrix, typename Load>
bool eliminate(Matrix& K, Load& x) {
  const Eigen::Index n = K.rows();
  const double scale = K.cwiseAbs().maxCoeff();
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index p = k;
    for (Eigen::Index r = k + 1; r < n; ++r)
      if (std::abs(K(r, k)) > std::abs(K(p, k))) p = r;
    if (!(std::abs(K(p, k)) > 1e-12 * scale)) return false;
    if (p != k) K.row(p).swap(K.row(k)), x.row(p).swap(x.row(k));
    const double inv = 1.0 / K(k, k);
    for (Eigen::Index r = k + 1; r < n; ++r) {
      const double f = K(r, k) * inv;
      if (f == 0.0) continue;
      for (Eigen::Index c = k + 1; c < n; ++c) K(r, c) -= f * K(k, c);
      for (int c = 0; c < 6; ++c) x(r, c) -= f * x(k, c);
    }
  }
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    for (Eigen::Index c = k + 1; c < n; ++c)
      for (int j = 0; j < 6; ++j) x(k, j) -= K(k, c) * x(c, j);
    for (int j = 0; j < 6; ++j) x(k, j) /= K(k, k);
  }
  return true;
}

// q = -K^-1 L for a local system, after symmetric diagonal scaling (so that spins and translations,
// whose stiffnesses differ by R^2, pivot on one scale); the SVD pseudo-inverse when a scaled pivot
// falls below 1e-12 of the largest entry (a free spin). Returns whether the pseudo-inverse was used.
template <typename Matrix, typename Load>
bool solve_scaled(Matrix& K, Load& x) {
  using Vector = Eigen::Matrix<double, Matrix::RowsAtCompileTime, 1, 0, Matrix::MaxRowsAtCompileTime, 1>;
  Vector s(K.rows());
  for (Eigen::Index a = 0; a < K.rows(); ++a) s[a] = K(a, a) > 0 ? 1.0 / std::sqrt(K(a, a)) : 1.0;
  K = s.asDiagonal() * K * s.asDiagonal();
  x = s.asDiagonal() * x;
  Matrix LU = K;
  Load y = x;
  const bool regular = eliminate(LU, y);
  if (regular) {
    x = y;
  } else {
    Eigen::JacobiSVD<Matrix> svd(K, Eigen::ComputeFullU | Eigen::ComputeFullV);
    svd.setThreshold(1e-12);
    x = svd.solve(x);
  }
  x = s.asDiagonal() * x;
  return !regular;
}

}  // namespace

PairSolution solve_pair(const PairProblem& P, bool rotations, bool self_image) {
  PairSolution out;
  if (rotations && !self_image) {  // the common case, at fixed size
    Matrix12 K = P.K;
    Matrix12x6 x = -P.load;
    out.pseudo_inverse = solve_scaled(K, x);
    out.q = x;
    return out;
  }
  // The unknowns that exist, as indices into (u_i, theta_i, u_j, theta_j).
  std::array<int, 12> idx{};
  int n = 0;
  for (int side = 0; side < (self_image ? 1 : 2); ++side)
    for (int k = 0; k < (rotations ? 6 : 3); ++k) idx[n++] = 6 * side + k;
  LocalMatrix K(n, n);
  LocalLoad x(n, 6);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) K(a, b) = P.K(idx[a], idx[b]);
    x.row(a) = -P.load.row(idx[a]);
  }
  out.pseudo_inverse = solve_scaled(K, x);
  for (int a = 0; a < n; ++a) out.q.row(idx[a]) = x.row(a);
  if (self_image) out.q.bottomRows<6>() = out.q.topRows<6>();
  return out;
}

unsigned stop_sliding_columns(const PairSystem& S, std::size_t c, const Matrix12x6& q,
                              const std::array<double, 6>& column_sign) {
  const ContactNetwork& net = *S.network;
  unsigned mask = 0;
  for (int m = 0; m < 6; ++m) {
    const Vec3 dl = unit_strain(m) * net.branch[c] + q.col(m).segment<3>(6) - q.col(m).segment<3>(0);
    const Vec3 theta_i = q.col(m).segment<3>(3), theta_j = q.col(m).segment<3>(9);
    const double lambda = column_sign[m] * plastic_multiplier_rate(net, c, dl, theta_i, theta_j);
    if (lambda < -multiplier_tie * net.tangential_stiffness[c] * dl.norm()) mask |= 1u << m;
  }
  return mask;
}

}  // namespace stiff
