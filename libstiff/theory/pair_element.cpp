#include "libstiff/theory/pair_element.hpp"

#include <array>

#include "libstiff/tensor/voigt.hpp"

namespace stiff {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

// d sigma for a change of F by dF and of l by dl: -(1/V) sym(dF (x) l + F (x) dl).
Vec6 stress_increment(const Vec3& dF, const Vec3& l, const Vec3& F, const Vec3& dl, double V) {
  return -voigt_of_symmetric_part(dF * l.transpose() + F * dl.transpose()) / V;
}

// The element of a contact Jacobian J at branch l, carrying force F_geom in the stress (zero
// without prestress terms), laid out as assemble() adds it into K, L and the stress rows.
PairElement element_of(const ContactJacobian& J, const Vec3& l, const Vec3& F_geom, double V) {
  PairElement e;  // every block is set below
  // Residual rows R_ui = -F, R_thi = T_i, R_uj = F, R_thj = T_j, by (l, theta_i, theta_j).
  const std::array<std::array<Mat3, 3>, 4> rows{{{-J.F_l, -J.F_ti, -J.F_tj},
                                                 {J.Ti_l, J.Ti_ti, J.Ti_tj},
                                                 {J.F_l, J.F_ti, J.F_tj},
                                                 {J.Tj_l, J.Tj_ti, J.Tj_tj}}};
  std::array<Mat3, 6> E;
  for (int m = 0; m < 6; ++m) E[m] = unit_strain(m);
  for (int r = 0; r < 4; ++r) {
    const auto& [d_l, d_ti, d_tj] = rows[r];
    // u_i enters as dl = -du_i, u_j as dl = +du_j; K = -dR/dq.
    e.K.block<3, 3>(3 * r, 0) = d_l;
    e.K.block<3, 3>(3 * r, 3) = -d_ti;
    e.K.block<3, 3>(3 * r, 6) = -d_l;
    e.K.block<3, 3>(3 * r, 9) = -d_tj;
    for (int m = 0; m < 6; ++m) e.load.block<3, 1>(3 * r, m) = -d_l * (E[m] * l);
  }
  for (int b = 0; b < 3; ++b) {
    const Vec3 u = Vec3::Unit(b);
    const Vec6 by_l = stress_increment(J.F_l * u, l, F_geom, u, V);
    e.stress_dofs.col(b) = -by_l;
    e.stress_dofs.col(6 + b) = by_l;
    e.stress_dofs.col(3 + b) = stress_increment(J.F_ti * u, l, F_geom, Vec3::Zero(), V);
    e.stress_dofs.col(9 + b) = stress_increment(J.F_tj * u, l, F_geom, Vec3::Zero(), V);
  }
  for (int m = 0; m < 6; ++m) {
    const Vec3 dl = E[m] * l;
    e.stress_strain.col(m) = stress_increment(J.F_l * dl, l, F_geom, dl, V);
  }
  return e;
}

}  // namespace

PairElement PairElement::zero() {
  PairElement e;
  e.K.setZero();
  e.load.setZero();
  e.stress_dofs.setZero();
  e.stress_strain.setZero();
  return e;
}

PairElement contact_element(const ContactNetwork& net, std::size_t c, ContactState state, bool geometric) {
  const ContactJacobian J = contact_jacobian(net, c, state, geometric);
  const Vec3 F_geom = geometric ? net.contact_force(c) : Vec3::Zero();
  return element_of(J, net.branch[c], F_geom, net.volume());
}

PairElement material_element(const Mat3& K, const Vec3& l, double a_i, double a_j, double V) {
  // slip = dl + [n]x (a_i theta_i + a_j theta_j); T = -a [n]x F.
  const Vec3 n = l.normalized();
  const Mat3 N = dem::cross_matrix(n);
  ContactJacobian J;
  J.F_l = -K;
  J.F_ti = -a_i * K * N;
  J.F_tj = -a_j * K * N;
  J.Ti_l = -a_i * N * J.F_l;
  J.Ti_ti = -a_i * N * J.F_ti;
  J.Ti_tj = -a_i * N * J.F_tj;
  J.Tj_l = -a_j * N * J.F_l;
  J.Tj_ti = -a_j * N * J.F_ti;
  J.Tj_tj = -a_j * N * J.F_tj;
  return element_of(J, l, Vec3::Zero(), V);
}

}  // namespace stiff
