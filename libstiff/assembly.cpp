#include "libstiff/assembly.hpp"

#include <array>
#include <cmath>

#include "libstiff/voigt.hpp"

namespace stiff {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

// d sigma_c for a change of F by dF and of l by dl: -(1/V) sym(dF (x) l + F (x) dl).
Vec6 stress_increment(const Vec3& dF, const Vec3& l, const Vec3& F, const Vec3& dl, double V) {
  return -voigt_of_symmetric_part(dF * l.transpose() + F * dl.transpose()) / V;
}

}  // namespace

Assembly assemble(const ContactNetwork& net, const DofMap& dofs, const AssemblyOptions& opt) {
  const double V = net.volume();
  const std::size_t nc = net.n_contacts();
  Assembly out;
  out.load = Eigen::MatrixXd::Zero(dofs.size, 6);
  out.stress_dofs = StressRows::Zero(6, dofs.size);
  out.stress_strain = Matrix6::Zero();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(nc * (dofs.rotations ? 144 : 36));
  std::array<Mat3, 6> E;
  for (int m = 0; m < 6; ++m) E[m] = unit_strain(m);

  for (std::size_t c = 0; c < nc; ++c) {
    if (!opt.contact_active.empty() && !opt.contact_active[c]) continue;
    const ContactState state = opt.contact_state.empty() ? ContactState::sticking : opt.contact_state[c];
    const ContactJacobian J = contact_jacobian(net, c, state, opt.geometric);
    const std::int32_t i = net.first[c], j = net.second[c];
    const Vec3& l = net.branch[c];
    const Vec3 F = net.contact_force(c);

    // Residual rows: R_ui = -F, R_thi = T_i, R_uj = F, R_thj = T_j; their derivatives by
    // (l, theta_i, theta_j).
    struct Row {
      std::int32_t dof;
      Mat3 d_l, d_ti, d_tj;
    };
    const std::array<Row, 4> rows{{{dofs.translation[i], -J.F_l, -J.F_ti, -J.F_tj},
                                   {dofs.rotation[i], J.Ti_l, J.Ti_ti, J.Ti_tj},
                                   {dofs.translation[j], J.F_l, J.F_ti, J.F_tj},
                                   {dofs.rotation[j], J.Tj_l, J.Tj_ti, J.Tj_tj}}};
    // Unknowns: u_i enters as dl = -du_i, u_j as dl = +du_j.
    for (const Row& row : rows) {
      if (row.dof < 0) continue;
      const std::array<std::pair<std::int32_t, Mat3>, 4> cols{{{dofs.translation[i], row.d_l},
                                                               {dofs.rotation[i], -row.d_ti},
                                                               {dofs.translation[j], -row.d_l},
                                                               {dofs.rotation[j], -row.d_tj}}};
      // K = -dR/dq: for u_i, -dR/du_i = +d_l; for u_j, -d_l; for theta, -d_theta.
      for (const auto& [col, block] : cols) {
        if (col < 0) continue;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            if (block(a, b) != 0.0) triplets.emplace_back(row.dof + a, col + b, block(a, b));
      }
      for (int m = 0; m < 6; ++m) out.load.block<3, 1>(row.dof, m) -= row.d_l * (E[m] * l);
    }

    // Stress sensitivities of this contact.
    const Vec3 F_geom = opt.geometric ? F : Vec3::Zero();
    for (int b = 0; b < 3; ++b) {
      const Vec3 e = Vec3::Unit(b);
      const Vec6 by_l = stress_increment(J.F_l * e, l, F_geom, e, V);
      if (dofs.translation[i] >= 0) out.stress_dofs.col(dofs.translation[i] + b) -= by_l;
      if (dofs.translation[j] >= 0) out.stress_dofs.col(dofs.translation[j] + b) += by_l;
      if (dofs.rotation[i] >= 0)
        out.stress_dofs.col(dofs.rotation[i] + b) += stress_increment(J.F_ti * e, l, F_geom, Vec3::Zero(), V);
      if (dofs.rotation[j] >= 0)
        out.stress_dofs.col(dofs.rotation[j] + b) += stress_increment(J.F_tj * e, l, F_geom, Vec3::Zero(), V);
    }
    for (int m = 0; m < 6; ++m) {
      const Vec3 dl = E[m] * l;
      out.stress_strain.col(m) += stress_increment(J.F_l * dl, l, F_geom, dl, V);
    }
  }
  if (opt.geometric) {
    // sigma = -(1/V) sum sym(F (x) l) and dV/V = tr(epsilon): d sigma gains -sigma tr(epsilon).
    Mat3 sigma = Mat3::Zero();
    for (std::size_t c = 0; c < nc; ++c)
      if (opt.contact_active.empty() || opt.contact_active[c])
        sigma -= net.contact_force(c) * net.branch[c].transpose() / V;
    const Vec6 s = voigt_of_symmetric_part(sigma);
    for (int m = 0; m < 3; ++m) out.stress_strain.col(m) -= s;
  }
  out.K.resize(dofs.size, dofs.size);
  out.K.setFromTriplets(triplets.begin(), triplets.end());
  out.K.makeCompressed();
  out.symmetric = asymmetry(out.K) <= 1e-13;
  return out;
}

double asymmetry(const SparseMatrix& K) {
  const SparseMatrix Kt = K.transpose();
  const SparseMatrix D = K - Kt;
  double dmax = 0, kmax = 0;
  for (int k = 0; k < D.nonZeros(); ++k) dmax = std::max(dmax, std::abs(D.valuePtr()[k]));
  for (int k = 0; k < K.nonZeros(); ++k) kmax = std::max(kmax, std::abs(K.valuePtr()[k]));
  return kmax > 0 ? dmax / kmax : 0.0;
}

}  // namespace stiff
