#include "libstiff/assembly/contact_jacobian.hpp"

namespace stiff {

namespace {
using dem::Real;

Vec3 slip_direction(const ContactNetwork& net, std::size_t c) {
  const double ft = net.tangential_force[c].norm();
  return ft > 0.0 ? Vec3(net.tangential_force[c] / ft) : Vec3::Zero();
}

// The law's lever arm (libdem/contact/kinematics.hpp) of contact c's particle p.
double lever_arm(const ContactNetwork& net, std::size_t c, std::int32_t p) {
  return dem::lever_arm<Real>(net.radius[static_cast<std::size_t>(p)], net.overlap[c]);
}

// The law's kinematics over a quasi-static increment (rotations theta = dt w with dt = 1):
// the slip and the twist of contact c for a branch change dl and rotations theta_i, theta_j.
struct Kinematics {
  Vec3 n;
  double a_i, a_j;
  Vec3 slip(const Vec3& dl, const Vec3& theta_i, const Vec3& theta_j) const {
    return dem::vec3(dem::contact_slip<Real>(dem::real3(dl), dem::real3(n), a_i, dem::real3(theta_i), a_j,
                                             dem::real3(theta_j), 1.0));
  }
  double twist(const Vec3& theta_i, const Vec3& theta_j) const {
    return dem::contact_twist<Real>(dem::real3(theta_i), dem::real3(theta_j), dem::real3(n), 0.5);
  }
};

Kinematics kinematics(const ContactNetwork& net, std::size_t c) {
  return {net.normal[c], lever_arm(net, c, net.first[c]), lever_arm(net, c, net.second[c])};
}

// The slip and the twist are linear in (dl, theta_i, theta_j): their derivatives are their
// values on unit arguments (exact: each entry is one product).
struct KinematicMaps {
  Mat3 slip_l, slip_ti, slip_tj;          // d slip / d(l, theta_i, theta_j)
  Eigen::RowVector3d twist_ti, twist_tj;  // d twist / d(theta_i, theta_j)
};

KinematicMaps maps(const Kinematics& k) {
  KinematicMaps m;
  const Vec3 zero = Vec3::Zero();
  for (int e = 0; e < 3; ++e) {
    const Vec3 unit = Vec3::Unit(e);
    m.slip_l.col(e) = k.slip(unit, zero, zero);
    m.slip_ti.col(e) = k.slip(zero, unit, zero);
    m.slip_tj.col(e) = k.slip(zero, zero, unit);
    m.twist_ti(e) = k.twist(unit, zero);
    m.twist_tj(e) = k.twist(zero, unit);
  }
  return m;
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
  const Kinematics k = kinematics(net, c);
  const Vec3& n = k.n;
  const double r = net.distance[c];
  const KinematicMaps d = maps(k);
  const Mat3 K_c = material_tangent(net, c, state);
  const Mat3 N = dem::cross_matrix(n);
  ContactJacobian J;
  // The material part: dF = -K_c d slip.
  J.F_l = -K_c * d.slip_l;
  J.F_ti = -K_c * d.slip_ti;
  J.F_tj = -K_c * d.slip_tj;
  if (geometric) {
    const Vec3& f_T = net.tangential_force[c];
    const double f_N = net.normal_force[c];
    const Mat3 P = Mat3::Identity() - n * n.transpose();
    // dn = P dl / r: f_N dn, and the carry of f_T by the minimal rotation, -n (f_T . dn).
    J.F_l += (f_N / r) * P - (1.0 / r) * n * f_T.transpose();
    // The carry's twist turns f_T about n: d f_T = d twist n x f_T.
    const Vec3 turned = n.cross(f_T);
    J.F_ti += turned * d.twist_ti;
    J.F_tj += turned * d.twist_tj;
  }
  // T = -a [n]x F: d T = -da n x F - a dn x F - a n x dF with da = -d delta / 2 = n . dl / 2.
  J.Ti_l = -k.a_i * N * J.F_l;
  J.Ti_ti = -k.a_i * N * J.F_ti;
  J.Ti_tj = -k.a_i * N * J.F_tj;
  J.Tj_l = -k.a_j * N * J.F_l;
  J.Tj_ti = -k.a_j * N * J.F_ti;
  J.Tj_tj = -k.a_j * N * J.F_tj;
  if (geometric) {
    const Vec3 F = net.contact_force(c);
    const Mat3 P = Mat3::Identity() - n * n.transpose();
    const Mat3 lever = -0.5 * n.cross(F) * n.transpose();
    const Mat3 turn = dem::cross_matrix(F) * P / r;  // -a dn x F = a F x dn
    J.Ti_l += lever + k.a_i * turn;
    J.Tj_l += lever + k.a_j * turn;
  }
  return J;
}

double plastic_multiplier_rate(const ContactNetwork& net, std::size_t c, const Vec3& dl,
                               const Vec3& theta_i, const Vec3& theta_j) {
  const Kinematics k = kinematics(net, c);
  const Vec3 s = slip_direction(net, c);
  return -net.tangential_stiffness[c] * s.dot(k.slip(dl, theta_i, theta_j)) +
         net.friction * net.normal_stiffness[c] * k.n.dot(dl);
}

}  // namespace stiff
