#include "libstiff/theory/mean_field.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "libstiff/solve/stopwatch.hpp"
#include "libstiff/tensor/voigt.hpp"

namespace stiff {

namespace {


// One orientation class: sums of the rotated environments and partner tangents.
struct ClassSum {
  Environment environment;
  Mat3 partner = Mat3::Zero();
  std::size_t count = 0;
  void add(const Environment& e, const Mat3& K) {
    environment.E += e.E, environment.G += e.G, partner += K, ++count;
  }
  void add(const ClassSum& o) {
    environment.E += o.environment.E, environment.G += o.environment.G, partner += o.partner, count += o.count;
  }
};

int class_of(double cos_theta, int bins) {
  return std::clamp(static_cast<int>(std::floor(0.5 * (cos_theta + 1.0) * bins)), 0, bins - 1);
}

Mat3 about_e3(double angle) {
  return Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
}

}  // namespace

Mat3 contact_frame(const Vec3& m) {
  const double ct = std::clamp(m.z(), -1.0, 1.0), st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
  // cos and sin of the azimuth without atan2 (phi = 0 on the axis, as atan2(0, 0) gives).
  const double rho = std::hypot(m.x(), m.y());
  const double cp = rho > 0 ? m.x() / rho : 1.0, sp = rho > 0 ? m.y() / rho : 0.0;
  Mat3 F;
  F.row(0) = Vec3(ct * cp, ct * sp, -st);
  F.row(1) = Vec3(-sp, cp, 0.0);
  F.row(2) = Vec3(st * cp, st * sp, ct);
  return F;
}

Environment rotate(const Environment& env, const Mat3& Q) {
  // T[:, m] = coefficients of Q^T E^(m) Q, entry by entry: (Q^T E^(m) Q)_ab = sym(Q_ka Q_lb) for
  // E^(m) = sym(e_k e_l^T), doubled off the diagonal as the coefficients are.
  Eigen::Matrix<double, 6, 6> T;
  for (int m = 0; m < 6; ++m) {
    const auto [k, l] = voigt_pairs[m];
    for (int r = 0; r < 6; ++r) {
      const auto [a, b] = voigt_pairs[r];
      const double v = 0.5 * (Q(k, a) * Q(l, b) + Q(l, a) * Q(k, b));
      T(r, m) = a == b ? v : 2.0 * v;
    }
  }
  Environment out;
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b)
      out.E.block<3, 3>(3 * a, 3 * b).noalias() = Q * env.E.block<3, 3>(3 * a, 3 * b) * Q.transpose();
    const Eigen::Matrix<double, 3, 6> QG = Q * env.G.block<3, 6>(3 * a, 0);
    out.G.block<3, 6>(3 * a, 0).noalias() = QG * T;
  }
  return out;
}

MeanFieldPair solve_mean_field_pair(const Environment& A, const Environment& B, const PairElement& partner,
                                    bool rotations) {
  PairProblem P;
  P.K = partner.K;
  P.K.block<6, 6>(0, 0) += A.E;
  P.K.block<6, 6>(6, 6) += B.E;
  P.load = partner.load;
  P.load.block<6, 6>(0, 0) += A.G;
  P.load.block<6, 6>(6, 0) += B.G;
  MeanFieldPair out;
  out.solution = solve_pair(P, rotations, false);
  out.A = partner.stress_strain + partner.stress_dofs.lazyProduct(out.solution.q);  // small: no GEMM
  return out;
}

TheoryEstimate statistical_estimate(const PairSystem& S, const SolveOptions& opt, const StatisticalOptions& so) {
  const auto t0 = Clock::now();
  if (so.bins < 1) throw std::invalid_argument("statistical estimate: bins must be >= 1, not " + std::to_string(so.bins));
  const ContactNetwork& net = *S.network;
  const std::size_t nc = net.n_contacts();
  const int bins = so.isotropic ? 1 : so.bins;
  const auto& active = S.backbone.active_contact;
  auto is_pair = [&](std::size_t c) { return active[c] && net.first[c] != net.second[c]; };

  // Class sums in contact frames, per fixed block of contacts, then the blocks in order: the
  // same sums for any thread count.
  constexpr std::int64_t block = 1024;
  const std::int64_t n_blocks = (static_cast<std::int64_t>(nc) + block - 1) / block;
  std::vector<std::vector<ClassSum>> partial(n_blocks, std::vector<ClassSum>(bins));
#pragma omp parallel for schedule(static)
  for (std::int64_t b = 0; b < n_blocks; ++b)
    for (std::int64_t c = b * block; c < std::min<std::int64_t>((b + 1) * block, nc); ++c) {
      if (!is_pair(c)) continue;
      const PairElement& e = S.element[c];
      const Mat3 K = material_tangent(net, c, S.state[c]);
      for (int side = 0; side < 2; ++side) {
        const std::int32_t p = side == 0 ? net.first[c] : net.second[c];
        const Vec3 m = side == 0 ? net.normal[c] : Vec3(-net.normal[c]);
        const Environment lab{S.diagonal[p] - e.K.block<6, 6>(6 * side, 6 * side),
                              S.load[p] - e.load.block<6, 6>(6 * side, 0)};
        const Mat3 F = contact_frame(m);
        const int k = so.isotropic ? 0 : class_of(m.z(), bins);
        partial[b][k].add(rotate(lab, F), F * K * F.transpose());
      }
    }
  std::vector<ClassSum> sum(bins);
  for (const auto& p : partial)
    for (int k = 0; k < bins; ++k) sum[k].add(p[k]);
  std::vector<Environment> mean(bins);
  std::vector<Mat3> partner(bins, Mat3::Zero());
  for (int k = 0; k < bins; ++k) {
    if (!sum[k].count) continue;
    const double w = 1.0 / static_cast<double>(sum[k].count);
    mean[k] = {sum[k].environment.E * w, sum[k].environment.G * w};
    partner[k] = sum[k].partner * w;
  }
  if (so.isotropic) {
    // Average about the normal: the single class then has no preferred direction in the tangent plane.
    constexpr int turns = 12;
    Environment env;
    Mat3 K = Mat3::Zero();
    for (int t = 0; t < turns; ++t) {
      const Mat3 Q = about_e3(2 * std::numbers::pi * t / turns);
      const Environment r = rotate(mean[0], Q);
      env.E += r.E / turns, env.G += r.G / turns;
      K += Q * partner[0] * Q.transpose() / turns;
    }
    mean[0] = env;
    partner[0] = K;
  }

  // Contributions summed per fixed block of contacts (as the class sums), then the blocks in order.
  std::vector<Matrix6> contribution(n_blocks, Matrix6::Zero()), affine(n_blocks, Matrix6::Zero());
  std::vector<unsigned> stop(nc, 0);
  std::vector<std::uint8_t> pseudo(nc, 0);
  const double V = net.volume();
#pragma omp parallel for schedule(dynamic, 1)
  for (std::int64_t b = 0; b < n_blocks; ++b)
    for (std::int64_t c = b * block; c < std::min<std::int64_t>((b + 1) * block, nc); ++c) {
      if (!active[c]) continue;
      PairSolution sol;
      if (!is_pair(c)) {  // a particle touching its own image has no partner class: its network pair problem
        sol = solve_pair(network_pair_problem(S, c), S.rotations, true);
        contribution[b] += S.element[c].stress_strain + S.element[c].stress_dofs.lazyProduct(sol.q);
        affine[b] += S.element[c].stress_strain;
      } else {
        const Vec3& n = net.normal[c];
        const Mat3 FA = contact_frame(n), FB = contact_frame(-n);
        const int kA = so.isotropic ? 0 : class_of(n.z(), bins), kB = so.isotropic ? 0 : class_of(-n.z(), bins);
        PairElement e = S.element[c];
        if (so.partner == PartnerStiffness::class_mean) {
          // The material part of the contact's element takes its class's mean tangent; prestress terms stay its own.
          const double a_i = net.arm(c, net.first[c]), a_j = net.arm(c, net.second[c]);
          // The material element is linear in the tangent: one element of the difference.
          const Mat3 dK = FA.transpose() * partner[kA] * FA - material_tangent(net, c, S.state[c]);
          const PairElement d = material_element(dK, net.branch[c], a_i, a_j, V);
          e.K += d.K;
          e.load += d.load;
          e.stress_dofs += d.stress_dofs;
          e.stress_strain += d.stress_strain;
        }
        const MeanFieldPair mf =
            solve_mean_field_pair(rotate(mean[kA], FA.transpose()), rotate(mean[kB], FB.transpose()), e, S.rotations);
        sol = mf.solution;
        contribution[b] += mf.A;
        affine[b] += e.stress_strain;
      }
      pseudo[c] = sol.pseudo_inverse;
      if (S.state[c] == ContactState::sliding) stop[c] = stop_sliding_columns(S, c, sol.q, opt.column_sign);
    }

  TheoryEstimate est;
  est.name = "statistical";
  est.A = est.A_affine = S.volume_term;
  for (std::int64_t b = 0; b < n_blocks; ++b) est.A += contribution[b], est.A_affine += affine[b];
  for (std::size_t c = 0; c < nc; ++c) {
    if (!active[c]) continue;
    ++est.n_pairs;
    est.n_pseudo_inverse += pseudo[c];
  }
  finish_estimate(est, stop, S.n_sliding, seconds_since(t0));
  return est;
}

}  // namespace stiff
