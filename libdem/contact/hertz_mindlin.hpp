#pragma once
// The Hertz–Mindlin law on any number type P (v3.hpp): the one statement of the law that the
// DEM's pair kernels (every lane of libdem/force/simd/pair_kernel.hpp), the scalar API
// (contact_law.hpp) and libstiff all instantiate, so the three cannot drift apart and the
// kernels of every width give the same bits.
//
// Hertz normal force, tangential spring with Mindlin stiffness capped by Coulomb sliding. F is
// the force exerted by i on j: F = f_N n + f_T with f_N > 0 in compression.
//
// Tangential history: we store the tangential FORCE f_T (not the elastic tangential
// displacement) and update it incrementally, df_T = -K_T(delta) P dDelta. Storing the
// displacement xi with f_T = -K_T(delta) xi would add a term -(dK_T/d delta) xi d delta that
// couples normal motion into the tangential force: the frozen (sticking) contact tangent would
// then be non-symmetric and depend on the history. With the force stored, the frozen tangent is
// exactly K_N n n^T + K_T P — symmetric — which is what the mu = 1 case must show. The stored
// force is carried objectively when the contact frame turns (carry_tangential, kinematics.hpp).
#include "libdem/contact/kinematics.hpp"

namespace dem {

// The law's constants as products formed once, in plain doubles (what the kernels' input holds):
// f_N = (normal_force * a) * delta, K_N = normal_stiffness * a, K_T = tangential_stiffness * a.
struct HertzMindlinFactors {
  double normal_force;          // (4/3) E*
  double normal_stiffness;      // 2 E*
  double tangential_stiffness;  // 8 G*
  double friction;              // mu
};

template <class P>
[[gnu::always_inline]] inline typename P::D effective_radius(typename P::D Ri, typename P::D Rj) {
  return Ri * Rj / (Ri + Rj);
}
// The contact radius a = sqrt(R* delta).
template <class P>
[[gnu::always_inline]] inline typename P::D contact_radius(typename P::D overlap, typename P::D R_eff) {
  return P::sqrt(R_eff * overlap);
}

// The law with its constants in every lane of P.
template <class P>
struct HertzMindlinLaw {
  using D = typename P::D;
  using M = typename P::M;
  D normal_force_factor, normal_stiffness_factor, tangential_stiffness_factor, friction;

  static HertzMindlinLaw of(const HertzMindlinFactors& f) {
    return {P::set1(f.normal_force), P::set1(f.normal_stiffness), P::set1(f.tangential_stiffness),
            P::set1(f.friction)};
  }
  // f_N = (4/3) E* sqrt(R*) delta^{3/2} = (4/3) E* a delta
  [[gnu::always_inline]] D normal_force(D a, D overlap) const { return normal_force_factor * a * overlap; }
  // K_N = d f_N / d delta = 2 E* a (the tangent, never the secant f_N / delta = (2/3) K_N)
  [[gnu::always_inline]] D normal_stiffness(D a) const { return normal_stiffness_factor * a; }
  // K_T = 8 G* a; d K_T / d delta = K_T / (2 delta), and d K_N / d delta = K_N / (2 delta)
  [[gnu::always_inline]] D tangential_stiffness(D a) const { return tangential_stiffness_factor * a; }

  // One increment of the tangential law: carry the stored force (ft_old, with the normal n_old it
  // was stored with; a zero n_old is a new contact, no force) into the frame of n, add the
  // elastic response to the tangential part of the slip (contact_slip), cap at mu f_N. Lanes
  // outside `active` (pairs not touching, whose values are garbage) never slide.
  [[gnu::always_inline]] V3<P> tangential_update(const V3<P>& ft_old, const V3<P>& n_old, const V3<P>& n,
                                                 D twist, D f_N, D K_T, const V3<P>& slip, M active,
                                                 M& sliding) const {
    const M has_history = P::gt(dot(n_old, n_old), P::set1(0.0));
    V3<P> ft = select<P>(has_history, carry_tangential<P>(ft_old, n_old, n, twist), zero3<P>());
    ft = ft - scaled(K_T, slip - scaled(n, dot(n, slip)));
    const D limit = friction * f_N;
    const D mag2 = dot(ft, ft);
    sliding = P::both(active, P::gt(mag2, limit * limit));
    if (P::any(sliding)) ft = select<P>(sliding, scaled(ft, limit / P::sqrt(mag2)), ft);
    return ft;
  }
};

}  // namespace dem
