#include "libstiff/theory/moment_closure.hpp"

#include <array>
#include <numbers>

#include "libstiff/solve/stopwatch.hpp"
#include "libstiff/tensor/voigt.hpp"

namespace stiff {

namespace {

Matrix6 isotropic(double bulk, double shear) {
  Matrix6 A = Matrix6::Zero();
  const double lambda = bulk - 2.0 * shear / 3.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) A(i, j) = lambda;
    A(i, i) += 2.0 * shear;
    A(i + 3, i + 3) = shear;
  }
  return A;
}

}  // namespace

FabricMoments balanced_closure(double k) { return {k - 1, 1, k / 3, -1, -1, 0}; }
FabricMoments independent_closure(double k) { return {k - 1, 0, (k - 1) / 3, 0, 0, 0}; }
FabricMoments cap60_closure(double k) {
  return {k - 1, (k - 1) / 4, 3 * (k - 1) / 8, -(k - 1) / 8, -(k - 1) / 64, -3 * (k - 1) / 64};
}

Environment environment_of_moments(const FabricMoments& f, const Vec3& m, double K_N, double K_T, double R) {
  const Mat3 I = Mat3::Identity();
  const Vec3 s1 = -f.a1 * m;
  const Mat3 s2 = f.b0 * I + f.b1 * m * m.transpose();
  auto s3 = [&](int i, int j, int k) {
    return f.c0 * m[i] * m[j] * m[k] + f.c1 * (m[i] * I(j, k) + m[j] * I(i, k) + m[k] * I(i, j));
  };
  const double r = R;
  Environment env;
  env.E.block<3, 3>(0, 0) = f.m0 * K_T * I + (K_N - K_T) * s2;
  env.E.block<3, 3>(0, 3) = -r * K_T * dem::cross_matrix(s1);
  env.E.block<3, 3>(3, 0) = r * K_T * dem::cross_matrix(s1);
  env.E.block<3, 3>(3, 3) = r * r * K_T * (f.m0 * I - s2);
  for (int col = 0; col < 6; ++col) {
    const Mat3 e = unit_strain(col);
    Vec3 gu = K_T * e * s1, gt = Vec3::Zero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) gu[i] += (K_N - K_T) * s3(i, j, k) * e(j, k);
    // (n x eps n)_i summed over the neighbours: e_ilm eps_mk Sigma2_lk.
    for (int i = 0; i < 3; ++i) {
      const int l = (i + 1) % 3, mm = (i + 2) % 3;
      for (int k = 0; k < 3; ++k) gt[i] += e(mm, k) * s2(l, k) - e(l, k) * s2(mm, k);
    }
    env.G.block<3, 1>(0, col) = -2 * R * gu;
    env.G.block<3, 1>(3, col) = -2 * R * r * K_T * gt;
  }
  return env;
}

ClosedForm closed_form(const FabricMoments& f, double K_N, double K_T, double C0) {
  const double dK = K_N - K_T;
  const double H_n = K_N + 0.5 * (f.m0 * K_T + dK * (f.b0 + f.b1));
  const double H_t = K_T + 0.5 * (f.m0 * K_T + dK * f.b0);
  const double D = f.m0 + 2 - f.b0;
  ClosedForm cf;
  cf.g_n = 1 + (-K_N + f.a1 * K_T - dK * (f.c0 + 2 * f.c1)) / H_n;
  cf.g_v = -dK * f.c1 / H_n;
  cf.f_t = 1 - 2 * (1 + f.b1) / D +
           (1 - (2 - f.a1) / D) * (K_T * (f.a1 - 1) - 2 * f.c1 * dK + (2 - f.a1) * (1 + f.b1) * K_T / D) /
               (H_t - (2 - f.a1) * (2 - f.a1) * K_T / (2 * D));
  cf.bulk = C0 * K_N * (cf.g_n + 3 * cf.g_v) / 9;
  cf.shear = C0 * (2 * cf.g_n * K_N + 3 * cf.f_t * K_T) / 30;
  cf.A = isotropic(cf.bulk, cf.shear);
  return cf;
}

MeasuredFabric measure_fabric(const PairSystem& S) {
  const ContactNetwork& net = *S.network;
  const std::size_t np = net.n_particles(), nc = net.n_contacts();
  const auto& active = S.backbone.active_contact;
  // Per particle: sums of its outward normals' first three moments.
  std::vector<Vec3> s1(np, Vec3::Zero());
  std::vector<Mat3> s2(np, Mat3::Zero());
  std::vector<std::array<double, 27>> s3(np, std::array<double, 27>{});
  std::vector<int> z(np, 0);
  MeasuredFabric out;
  double l2 = 0, kn = 0, kt = 0;
  std::size_t n_active = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    if (!active[c]) continue;
    ++n_active;
    const double w = net.branch[c].squaredNorm();
    l2 += w, kn += net.normal_stiffness[c] * w, kt += net.tangential_stiffness[c] * w;
    for (int side = 0; side < 2; ++side) {
      const std::int32_t p = side ? net.second[c] : net.first[c];
      const Vec3 n = side ? Vec3(-net.normal[c]) : net.normal[c];
      s1[p] += n, s2[p] += n * n.transpose(), ++z[p];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          for (int k = 0; k < 3; ++k) s3[p][(i * 3 + j) * 3 + k] += n[i] * n[j] * n[k];
    }
  }
  // Incidence averages of the other contacts' moments along the partner direction m.
  double m0 = 0, t1 = 0, t2 = 0, t3 = 0, count = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    if (!active[c]) continue;
    for (int side = 0; side < 2; ++side) {
      const std::int32_t p = side ? net.second[c] : net.first[c];
      const Vec3 m = side ? Vec3(-net.normal[c]) : net.normal[c];
      double mmm = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          for (int k = 0; k < 3; ++k) mmm += s3[p][(i * 3 + j) * 3 + k] * m[i] * m[j] * m[k];
      m0 += z[p] - 1, t1 += m.dot(s1[p]) - 1, t2 += m.dot(s2[p] * m) - 1, t3 += mmm - 1, count += 1;
    }
  }
  std::size_t n_particles = 0;
  for (std::size_t p = 0; p < np; ++p) n_particles += S.backbone.active_particle[p];
  if (count > 0) {
    FabricMoments& f = out.moments;
    f.m0 = m0 / count;
    f.a1 = -t1 / count;
    f.b0 = (f.m0 - t2 / count) / 2;
    f.b1 = f.m0 - 3 * f.b0;
    f.c1 = (-f.a1 - t3 / count) / 2;
    f.c0 = t3 / count - 3 * f.c1;
    out.K_N = kn / l2;
    out.K_T = kt / l2;
    out.C0 = l2 / net.volume();
  }
  out.coordination = n_particles ? 2.0 * static_cast<double>(n_active) / static_cast<double>(n_particles) : 0.0;
  return out;
}

ClosedFormEstimate closed_form_estimate(const PairSystem& S) {
  const auto t0 = Clock::now();
  ClosedFormEstimate out;
  out.fabric = measure_fabric(S);
  const MeasuredFabric& m = out.fabric;
  out.closed = closed_form(m.moments, m.K_N, m.K_T, m.C0);
  TheoryEstimate& est = out.estimate;
  est.name = "closed_form";
  est.A = out.closed.A;
  est.A_affine = closed_form(balanced_closure(m.coordination), m.K_N, m.K_T, m.C0).A;
  est.symmetry = symmetry_diagnostics(est.A, est.A_affine);
  est.seconds = seconds_since(t0);
  return out;
}

PublishedFrictionless jenkins2005_frictionless(double k, bool first_order) {
  const double psi = k / 3, c = 16 * std::numbers::pi;
  const double w1 = (166 - 11 * k) / 128, wt1 = (38 - 11 * k) / 128, w2 = -(k + 14) / 128;
  const double a1 = (19 * k - 22) / 48, a2 = (18 - 9 * k) / 48;
  const double p = (k - 2) * (k - 4), q = k * (k - 2), r = k * (k - 4), s = k * k;
  const double k1 = -(a1 * wt1 + a2 * wt1 + 2 * a2 * w2) + wt1 - (0.52 * p + 0.10 * q - 0.13 * r - 0.01 * s) / c;
  const double k2 = -a1 * w2 + w2 + (0.44 * p - 0.24 * q - 0.11 * r - 0.14 * s) / c;
  const double k3 = -(a1 * w2 + a2 * w2) + w2 - (0.44 * p - 0.42 * q - 0.11 * r + 0.04 * s) / c;
  const double e1 = -a1 * a1 + a1 + (1.96 * p + 3.3 * q + 0.49 * r + 0.32 * s) / c;
  const double e2 = -(2 * a1 * a2 + a2 * a2) + a2 - (2.16 * p + 2.30 * q + 0.54 * r - 0.06 * s) / c;
  const double z1 = e1 * w1 + e2 * w1 + 2 * e2 * w2, z2 = e1 * w2, z3 = e1 * w2 + e2 * w2;
  const double higher = first_order ? 0.0 : 1.0;
  PublishedFrictionless out;
  out.shear = 1 - 2 * ((w1 + 2 * w2) / psi - higher * (k1 + 2 * k2) / (psi * psi) + higher * (z1 + 2 * z2) / (psi * psi * psi));
  out.lame = 1 - 2 * ((w1 + 7 * w2) / psi - higher * (k1 + 2 * k2 + 5 * k3) / (psi * psi) +
                      higher * (z1 + 2 * z2 + 5 * z3) / (psi * psi * psi));
  // K = lambda + 2 mu / 3, and K_aff = (5/3) mu_aff since lambda_aff = mu_aff.
  out.bulk = (out.lame + 2 * out.shear / 3) / (5.0 / 3);
  return out;
}

}  // namespace stiff
