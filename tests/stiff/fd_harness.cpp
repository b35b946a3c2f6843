#include "tests/stiff/fd_harness.hpp"

#include <cmath>

#include "libstiff/tensor/voigt.hpp"

namespace stiff_test {

namespace {

struct Sample {
  Eigen::VectorXd residual;
  Eigen::Matrix<double, 6, 1> stress;
  bool same_branch = true;  // every contact on the slip branch it had at the base
};

Sample sample(const dem::State& base, const dem::HertzMindlin& law, bool rotations, const Eigen::VectorXd& q,
              const Mat3& E, const std::vector<std::uint8_t>& expected) {
  const dem::State s = increment(base, law, q, rotations, E);
  Sample out{residual(s, rotations), stiff::voigt_of_symmetric_part(love_weber_stress(s)), true};
  if (law.friction > 0) {
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
      if (s.pair_forces.overlap[k] <= 0) continue;
      const double cap = law.friction * s.pair_forces.normal_force[k];
      const double ft = s.history.tangential_force[k].norm();
      // At the cap (a tangential force turned exactly onto it counts as sliding).
      const bool at_cap = ft >= cap * (1.0 - 1e-12);
      const bool want = expected.empty() ? base.history.sliding[k] != 0 : expected[k] != 0;
      if (at_cap != want) out.same_branch = false;
    }
  }
  return out;
}

}  // namespace

FdJacobian finite_difference_jacobian(const dem::State& base, const dem::HertzMindlin& law, bool rotations,
                                      const FdOptions& opt) {
  const std::size_t n = base.particles.size();
  const int per = rotations ? 6 : 3;
  const int n_dof = per * static_cast<int>(n);
  FdJacobian fd;
  fd.K = Eigen::MatrixXd::Zero(n_dof, n_dof);
  fd.load = Eigen::MatrixXd::Zero(n_dof, 6);
  fd.stress_dofs = Eigen::MatrixXd::Zero(6, n_dof);
  fd.stress_strain = Eigen::MatrixXd::Zero(6, 6);
  fd.tested.assign(n_dof + 6, 0);
  const Sample at_zero = sample(base, law, rotations, Eigen::VectorXd::Zero(n_dof), Mat3::Zero(), opt.expected_sliding);

  // Derivative along one direction; `perturb(t)` returns the (q, E) at parameter t.
  auto derivative = [&](auto perturb, double h, Eigen::VectorXd& d_res, Eigen::Matrix<double, 6, 1>& d_stress) {
    if (!opt.one_sided) {
      const auto [qp, Ep] = perturb(h);
      const auto [qm, Em] = perturb(-h);
      const Sample p = sample(base, law, rotations, qp, Ep, opt.expected_sliding), m = sample(base, law, rotations, qm, Em, opt.expected_sliding);
      d_res = (p.residual - m.residual) / (2 * h);
      d_stress = (p.stress - m.stress) / (2 * h);
      return true;
    }
    for (double sign : {1.0, -1.0}) {
      const auto [q1, E1] = perturb(sign * h);
      const auto [q2, E2] = perturb(sign * 2 * h);
      const Sample s1 = sample(base, law, rotations, q1, E1, opt.expected_sliding), s2 = sample(base, law, rotations, q2, E2, opt.expected_sliding);
      if (!s1.same_branch || !s2.same_branch) continue;
      // f'(0) = (-3 f(0) + 4 f(h) - f(2h)) / (2h) + O(h^2), one-sided.
      d_res = (-3 * at_zero.residual + 4 * s1.residual - s2.residual) / (2 * sign * h);
      d_stress = (-3 * at_zero.stress + 4 * s1.stress - s2.stress) / (2 * sign * h);
      return true;
    }
    return false;
  };

  Eigen::VectorXd d_res;
  Eigen::Matrix<double, 6, 1> d_stress;
  for (int k = 0; k < n_dof; ++k) {
    const bool is_rotation = rotations && (k % per) >= 3;
    const double h = is_rotation ? opt.rotation_step : opt.translation_step;
    auto perturb = [&](double t) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(n_dof);
      q[k] = t;
      return std::pair<Eigen::VectorXd, Mat3>{q, Mat3::Zero()};
    };
    if (!derivative(perturb, h, d_res, d_stress)) continue;
    fd.K.col(k) = -d_res;
    fd.stress_dofs.col(k) = d_stress;
    fd.tested[k] = 1;
  }
  for (int m = 0; m < 6; ++m) {
    auto perturb = [&](double t) {
      return std::pair<Eigen::VectorXd, Mat3>{Eigen::VectorXd::Zero(n_dof), t * stiff::unit_strain(m)};
    };
    if (!derivative(perturb, opt.strain_step, d_res, d_stress)) continue;
    fd.load.col(m) = -d_res;
    fd.stress_strain.col(m) = d_stress;
    fd.tested[n_dof + m] = 1;
  }
  return fd;
}

std::vector<BlockError> compare_blocks(const FdJacobian& fd, const stiff::Assembly& as, bool rotations,
                                       std::size_t n_particles) {
  const int per = rotations ? 6 : 3;
  const int n_dof = per * static_cast<int>(n_particles);
  const Eigen::MatrixXd K = Eigen::MatrixXd(as.K);
  auto is_rot = [&](int k) { return rotations && (k % per) >= 3; };
  // Row kinds: 0 force, 1 torque. Column kinds: 0 translation, 1 rotation, 2 strain.
  double err[2][3] = {}, scale[2][3] = {}, s_err[3] = {}, s_scale[3] = {};
  for (int col = 0; col < n_dof + 6; ++col) {
    if (!fd.tested[col]) continue;
    const int ck = col < n_dof ? (is_rot(col) ? 1 : 0) : 2;
    for (int row = 0; row < n_dof; ++row) {
      const int rk = is_rot(row) ? 1 : 0;
      const double a = col < n_dof ? K(row, col) : as.load(row, col - n_dof);
      const double b = col < n_dof ? fd.K(row, col) : fd.load(row, col - n_dof);
      err[rk][ck] = std::max(err[rk][ck], std::abs(a - b));
      scale[rk][ck] = std::max(scale[rk][ck], std::abs(b));
    }
    for (int row = 0; row < 6; ++row) {
      const double a = col < n_dof ? as.stress_dofs(row, col) : as.stress_strain(row, col - n_dof);
      const double b = col < n_dof ? fd.stress_dofs(row, col) : fd.stress_strain(row, col - n_dof);
      s_err[ck] = std::max(s_err[ck], std::abs(a - b));
      s_scale[ck] = std::max(s_scale[ck], std::abs(b));
    }
  }
  const char* rn[2] = {"force", "torque"};
  const char* cn[3] = {"translation", "rotation", "strain"};
  std::vector<BlockError> out;
  for (int rk = 0; rk < (rotations ? 2 : 1); ++rk)
    for (int ck = 0; ck < 3; ++ck) {
      if (!rotations && ck == 1) continue;
      out.push_back({std::string(rn[rk]) + "/" + cn[ck], err[rk][ck], scale[rk][ck]});
    }
  for (int ck = 0; ck < 3; ++ck) {
    if (!rotations && ck == 1) continue;
    out.push_back({std::string("stress/") + cn[ck], s_err[ck], s_scale[ck]});
  }
  return out;
}

}  // namespace stiff_test
