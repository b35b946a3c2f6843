#pragma once
// The contact law, written once: the DEM integrates its force, libstiff differentiates it.
//
// Hertz normal force, tangential spring with Mindlin stiffness capped by Coulomb sliding.
// Conventions (STIFFNESS-NOTES.md): contact between particles i and j, branch l = x_j - x_i
// (periodic image included), n = l/|l| points from i to j, overlap delta = R_i + R_j - |l|.
// F is the force exerted by i on j: F = f_N n + f_T with f_N > 0 in compression. The force on i
// is -F. Lever arms r = R - delta/2 (rigid rotations of a pair are then exact zero modes).
//
// Tangential history: we store the tangential FORCE f_T (not the elastic tangential
// displacement) and update it incrementally, df_T = -K_T(delta) P dDelta. Storing the
// displacement xi with f_T = -K_T(delta) xi would add a term -(dK_T/d delta) xi d delta that
// couples normal motion into the tangential force: the frozen (sticking) contact tangent would
// then be non-symmetric and depend on the history. With the force stored, the frozen tangent is
// exactly K_N n n^T + K_T P — symmetric — which is what the mu = 1 case must show.
// The stored force is carried objectively when the contact frame turns (carry_tangential).
#include <cmath>

#include "libdem/contact/twist_series.hpp"
#include "libdem/core/vec.hpp"

namespace dem {

struct Material {
  double shear_modulus = 29e9;  // G, Pa
  double poisson = 0.2;         // nu
  double density = 2500.0;      // kg/m^3
  double young() const { return 2.0 * shear_modulus * (1.0 + poisson); }
};

// Hertz–Mindlin between two spheres of one material.
struct HertzMindlin {
  double effective_modulus = 0;        // E* = E / (2 (1 - nu^2)) = G / (1 - nu)
  double effective_shear_modulus = 0;  // G* = G / (2 (2 - nu))
  double friction = 0;                 // mu; 0 means frictionless: no tangential force at all

  static HertzMindlin of(const Material& m, double friction) {
    return {m.shear_modulus / (1.0 - m.poisson), m.shear_modulus / (2.0 * (2.0 - m.poisson)),
            friction};
  }
  static double effective_radius(double Ri, double Rj) { return Ri * Rj / (Ri + Rj); }
  // contact radius a = sqrt(R* delta)
  static double contact_radius(double overlap, double R_eff) { return std::sqrt(R_eff * overlap); }

  // f_N = (4/3) E* sqrt(R*) delta^{3/2} = (4/3) E* a delta
  double normal_force(double overlap, double R_eff) const {
    return (4.0 / 3.0) * effective_modulus * contact_radius(overlap, R_eff) * overlap;
  }
  // K_N = d f_N / d delta = 2 E* a (the tangent, never the secant f_N/delta = (2/3) K_N)
  double normal_stiffness(double overlap, double R_eff) const {
    return 2.0 * effective_modulus * contact_radius(overlap, R_eff);
  }
  // K_T = 8 G* a
  double tangential_stiffness(double overlap, double R_eff) const {
    return 8.0 * effective_shear_modulus * contact_radius(overlap, R_eff);
  }
  // d K_T / d delta = K_T / (2 delta), and d K_N / d delta = K_N / (2 delta)
};

// Rotates the stored tangential force with the contact frame: the minimal rotation taking
// n_old to n_new, then a twist by `twist` radians about n_new (the pair's mean spin about the
// normal over the increment). Both are exact rotations, so |f_T| is preserved and f_T stays
// perpendicular to n. Linearised: d f_T = -n (f_T . dn) + twist n x f_T.
[[gnu::always_inline]] inline Vec3 carry_tangential(const Vec3& ft, const Vec3& n_old, const Vec3& n_new, double twist) {
  // Rotation taking unit a to unit b, applied to v: v c + k x v + k (k.v) / (1 + c), with
  // k = a x b, c = a.b (Rodrigues with (1 - c)/|k|^2 = 1/(1 + c)): no square root, no division
  // by a vanishing |k|. Contacts never turn by anything near pi in one increment.
  const Vec3 k = n_old.cross(n_new);
  const double c = n_old.dot(n_new);
  Vec3 f = ft * c + k.cross(ft) + k * (k.dot(ft) / (1.0 + c));
  f -= n_new * n_new.dot(f);  // remove round-off out of the tangent plane
  if (twist != 0.0) {
    // Per step the twist is ~1e-6 rad: the series is exact to round-off there and spares a
    // sin and a cos per contact per step.
    const double t2 = twist * twist;
    const bool small = t2 < 1e-6;
    const double ct = small ? 1.0 - 0.5 * t2 + t2 * t2 * twist_series_inv24 : std::cos(twist);
    const double st = small ? twist * (1.0 - t2 * twist_series_inv6 + t2 * t2 * twist_series_inv120) : std::sin(twist);
    f = f * ct + n_new.cross(f) * st;  // f is perpendicular to n_new
  }
  return f;
}

// The state a contact carries from one increment to the next.
struct TangentialHistory {
  Vec3 force = Vec3::Zero();   // stored tangential force f_T (on j)
  Vec3 normal = Vec3::Zero();  // normal at the end of the last increment (zero: new contact)
  bool sliding = false;
};

struct ContactResult {
  double normal_force = 0;  // f_N
  Vec3 tangential_force = Vec3::Zero();
  bool sliding = false;
};

// One increment of the tangential law: carry the old force into the new frame, add the elastic
// response to the tangential part of the relative displacement increment `slip`, cap at
// mu f_N. `slip` is the displacement of j's contact point relative to i's over the increment.
[[gnu::always_inline]] inline Vec3 tangential_update(const HertzMindlin& law, const TangentialHistory& old, const Vec3& n,
                              double twist, double f_N, double K_T, const Vec3& slip,
                              bool& sliding) {
  Vec3 ft = old.normal.squaredNorm() > 0 ? carry_tangential(old.force, old.normal, n, twist)
                                         : Vec3::Zero();
  ft -= K_T * (slip - n * n.dot(slip));
  const double limit = law.friction * f_N;
  const double mag2 = ft.squaredNorm();
  sliding = mag2 > limit * limit;
  if (sliding) ft *= limit / std::sqrt(mag2);
  return ft;
}

// Contact tangent at a fixed state (the material part): dF = -K_c dDelta.
//   sticking:  K_c = K_N n n^T + K_T P
//   sliding in loading: K_c = K_N (n + mu s) n^T + beta K_T (P - s s^T),  s = f_T/|f_T|
// beta = 1 keeps the spring across the slip direction (what tangential_update does for a slip
// increment perpendicular to s: the trial force turns, and the cap rescales it back onto the
// cone, to first order a pure elastic rotation), so beta = 1 is the exact derivative of our law.
inline Mat3 contact_tangent(const Vec3& n, double K_N, double K_T) {
  return K_N * n * n.transpose() + K_T * (Mat3::Identity() - n * n.transpose());
}
inline Mat3 sliding_contact_tangent(const Vec3& n, const Vec3& slip_dir, double K_N, double K_T,
                                    double mu, double f_T_over_trial = 1.0) {
  const Mat3 P = Mat3::Identity() - n * n.transpose();
  return K_N * (n + mu * slip_dir) * n.transpose() +
         f_T_over_trial * K_T * (P - slip_dir * slip_dir.transpose());
}

}  // namespace dem
