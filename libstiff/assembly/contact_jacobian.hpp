#pragma once
// Exact first derivatives of one contact's generalised forces, as libdem's force routine
// computes them over a quasi-static increment, at a fixed contact and slip state: the lever
// arms, the slip and the twist are the law's own templates (libdem/contact/kinematics.hpp) on
// doubles, the stiffnesses the network's from HertzMindlin. docs/stiffness.md derives every term.
//
// The contact's residual: force F = f_N n + f_T on j (and -F on i), torques
// T_i = -a_i n x F and T_j = -a_j n x F with lever arms a = R - delta/2. Over an increment it is
// a function of the branch l (through n, delta, f_N, the carried f_T and the slip) and of the two
// rotations theta_i, theta_j (through the slip and the twist); the macroscopic strain and the
// translations enter only through l: dl = du_j - du_i + E l.
#include "libstiff/network/network.hpp"

namespace stiff {

// Which branch of the one-sided Coulomb tangent a contact takes.
enum class ContactState : std::uint8_t {
  sticking,  // elastic: dF_material = -(K_N n n^T + K_T P) slip
  sliding,   // at the cap, keeps sliding: dF_material = -(K_N (n + mu s) n^T + K_T (P - s s^T)) slip
};

struct ContactJacobian {
  // d(force on j)/d(l, theta_i, theta_j)
  Mat3 F_l, F_ti, F_tj;
  // d(torque on i)/d(...), d(torque on j)/d(...)
  Mat3 Ti_l, Ti_ti, Ti_tj;
  Mat3 Tj_l, Tj_ti, Tj_tj;
};

// The material tangent K_c of the contact (dF = -K_c slip), libdem's own.
Mat3 material_tangent(const ContactNetwork& network, std::size_t c, ContactState state);

// `geometric` adds the prestress terms: the turn of n carries f_N and f_T, the twist turns f_T,
// and the lever arms and the torque's normal move with the contact.
ContactJacobian contact_jacobian(const ContactNetwork& network, std::size_t c, ContactState state,
                                 bool geometric);

// Plastic multiplier rate of a contact at the cap for a relative motion (dl, theta_i, theta_j):
// lambda = s . df_T,trial - mu df_N = -K_T s . slip + mu K_N n . dl. It keeps sliding when
// lambda >= 0 and sticks when lambda < 0 (docs/stiffness.md, sliding contacts); the geometric
// parts of df_T are perpendicular to s and do not enter.
double plastic_multiplier_rate(const ContactNetwork& network, std::size_t c, const Vec3& dl,
                               const Vec3& theta_i, const Vec3& theta_j);

}  // namespace stiff
