#include "libstiff/assembly/contact_jacobian.hpp"

namespace stiff {

namespace {
Vec3 slip_direction(const ContactNetwork& net, std::size_t c) {
  const double ft = net.tangential_force[c].norm();
  return ft > 0.0 ? Vec3(net.tangential_force[c] / ft) : Vec3::Zero();
}
}  // namespace

Mat3 material_tangent(const ContactNetwork& net, std::size_t c, ContactState state) {
  const Vec3& n = net.normal[c];
  const double K_N = net.normal_stiffness[c], K_T = net.tangential_stiffness[c];
  if (state == ContactState::sliding && K_T > 0.0 && net.tangential_force[c].squaredNorm() > 0.0)
    return dem::sliding_contact_tangent(n, slip_direction(net, c), K_N, K_T, net.friction);
  return dem::contact_tangent(n, K_N, K_T);
}

ContactJacobian contact_jacobian(const ContactNetwork& net, std::size_t c, ContactState state,
                                 bool geometric) {
  const Vec3& n = net.normal[c];
  const double r = net.distance[c];
  const double a_i = net.arm(c, net.first[c]), a_j = net.arm(c, net.second[c]);
  const Mat3 K_c = material_tangent(net, c, state);
  const Mat3 N = dem::cross_matrix(n);
  ContactJacobian J;
  // slip = dl + [n]x (a_i theta_i + a_j theta_j)  (forces.cpp: slip = dl - spin x n)
  J.F_l = -K_c;
  J.F_ti = -a_i * K_c * N;
  J.F_tj = -a_j * K_c * N;
  if (geometric) {
    const Vec3& f_T = net.tangential_force[c];
    const double f_N = net.normal_force[c];
    const Mat3 P = Mat3::Identity() - n * n.transpose();
    // dn = P dl / r: f_N dn, and the carry of f_T by the minimal rotation, -n (f_T . dn).
    J.F_l += (f_N / r) * P - (1.0 / r) * n * f_T.transpose();
    // twist = (theta_i + theta_j) . n / 2 turns f_T about n.
    const Mat3 twist = 0.5 * n.cross(f_T) * n.transpose();
    J.F_ti += twist;
    J.F_tj += twist;
  }
  // T = -a [n]x F: d T = -da n x F - a dn x F - a n x dF with da = -d delta / 2 = n . dl / 2.
  J.Ti_l = -a_i * N * J.F_l;
  J.Ti_ti = -a_i * N * J.F_ti;
  J.Ti_tj = -a_i * N * J.F_tj;
  J.Tj_l = -a_j * N * J.F_l;
  J.Tj_ti = -a_j * N * J.F_ti;
  J.Tj_tj = -a_j * N * J.F_tj;
  if (geometric) {
    const Vec3 F = net.contact_force(c);
    const Mat3 P = Mat3::Identity() - n * n.transpose();
    const Mat3 lever = -0.5 * n.cross(F) * n.transpose();
    const Mat3 turn = dem::cross_matrix(F) * P / r;  // -a dn x F = a F x dn
    J.Ti_l += lever + a_i * turn;
    J.Tj_l += lever + a_j * turn;
  }
  return J;
}

double plastic_multiplier_rate(const ContactNetwork& net, std::size_t c, const Vec3& dl,
                               const Vec3& theta_i, const Vec3& theta_j) {
  const Vec3& n = net.normal[c];
  const Vec3 s = slip_direction(net, c);
  const Vec3 slip = dl + n.cross(net.arm(c, net.first[c]) * theta_i + net.arm(c, net.second[c]) * theta_j);
  return -net.tangential_stiffness[c] * s.dot(slip) + net.friction * net.normal_stiffness[c] * n.dot(dl);
}

}  // namespace stiff
