#pragma once
// The contact law's scalar API on Eigen vectors: the material, HertzMindlin with its constants,
// one increment of the tangential law, and the law's exact tangent. The law itself is written
// once, on any number type, in hertz_mindlin.hpp and kinematics.hpp: the functions here
// instantiate it on plain doubles (real.hpp), the DEM's SIMD kernels on their packs, so every
// caller computes the same bits.
//
// Conventions (docs/stiffness.md): contact between particles i and j, branch l = x_j - x_i
// (periodic image included), n = l/|l| points from i to j, overlap delta = R_i + R_j - |l|.
// F is the force exerted by i on j: F = f_N n + f_T with f_N > 0 in compression. The force on i
// is -F. Lever arms r = R - delta/2 (rigid rotations of a pair are then exact zero modes).
#include "libdem/contact/hertz_mindlin.hpp"
#include "libdem/contact/real.hpp"
#include "libdem/core/vec.hpp"

namespace dem {

struct Material {
  double shear_modulus = 29e9;  // G, Pa
  double poisson = 0.2;         // nu
  double density = 2500.0;      // kg/m^3
  double young() const { return 2.0 * shear_modulus * (1.0 + poisson); }
};

inline V3<Real> real3(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline Vec3 vec3(const V3<Real>& v) { return {v.x, v.y, v.z}; }

// Hertz–Mindlin between two spheres of one material.
struct HertzMindlin {
  double effective_modulus = 0;        // E* = E / (2 (1 - nu^2)) = G / (1 - nu)
  double effective_shear_modulus = 0;  // G* = G / (2 (2 - nu))
  double friction = 0;                 // mu; 0 means frictionless: no tangential force at all

  static HertzMindlin of(const Material& m, double friction) {
    return {m.shear_modulus / (1.0 - m.poisson), m.shear_modulus / (2.0 * (2.0 - m.poisson)),
            friction};
  }
  // The products the law's template multiplies by (HertzMindlinFactors), formed left to right.
  HertzMindlinFactors factors() const {
    return {(4.0 / 3.0) * effective_modulus, 2.0 * effective_modulus, 8.0 * effective_shear_modulus, friction};
  }
  HertzMindlinLaw<Real> on_doubles() const { return HertzMindlinLaw<Real>::of(factors()); }

  static double effective_radius(double Ri, double Rj) { return dem::effective_radius<Real>(Ri, Rj); }
  static double contact_radius(double overlap, double R_eff) { return dem::contact_radius<Real>(overlap, R_eff); }
  double normal_force(double overlap, double R_eff) const {
    return on_doubles().normal_force(contact_radius(overlap, R_eff), overlap);
  }
  double normal_stiffness(double overlap, double R_eff) const {
    return on_doubles().normal_stiffness(contact_radius(overlap, R_eff));
  }
  double tangential_stiffness(double overlap, double R_eff) const {
    return on_doubles().tangential_stiffness(contact_radius(overlap, R_eff));
  }
};

// carry_tangential (kinematics.hpp) on Eigen vectors.
inline Vec3 carry_tangential(const Vec3& ft, const Vec3& n_old, const Vec3& n_new, double twist) {
  return vec3(carry_tangential<Real>(real3(ft), real3(n_old), real3(n_new), twist));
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

// One increment of the tangential law (HertzMindlinLaw::tangential_update) on Eigen vectors.
// `slip` is the displacement of j's contact point relative to i's over the increment
// (contact_slip).
inline Vec3 tangential_update(const HertzMindlin& law, const TangentialHistory& old, const Vec3& n, double twist,
                              double f_N, double K_T, const Vec3& slip, bool& sliding) {
  return vec3(law.on_doubles().tangential_update(real3(old.force), real3(old.normal), real3(n), twist, f_N, K_T,
                                                 real3(slip), true, sliding));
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
