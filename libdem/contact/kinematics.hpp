#pragma once
// The contact's kinematics over one increment, on any number type P (v3.hpp): what the DEM's
// pair kernels evaluate in every lane, and what libstiff differentiates (the slip and the twist
// are linear in the rotations, so their derivatives are their values on unit rotations).
//
// Conventions: particles i and j, branch l = x_j - x_i (periodic image included), n = l / |l|
// from i to j, overlap delta = R_i + R_j - |l|, lever arms a = R - delta / 2 (rigid rotations of
// a pair are then exact zero modes). Over the increment the centres' relative displacement is
// dl and the particles turn by dt w_i, dt w_j.
#include "libdem/contact/twist_series.hpp"
#include "libdem/contact/v3.hpp"

namespace dem {

template <class P>
[[gnu::always_inline]] inline typename P::D contact_distance(const V3<P>& l) {
  return P::sqrt(dot(l, l));
}
template <class P>
[[gnu::always_inline]] inline typename P::D contact_overlap(typename P::D Ri, typename P::D Rj, typename P::D r) {
  return (Ri + Rj) - r;
}
// l * (1 / r): one division for the three components (the divider is the SIMD sweep's narrowest
// unit); libstiff's network forms the normal so too.
template <class P>
[[gnu::always_inline]] inline V3<P> contact_normal(const V3<P>& l, typename P::D r) {
  return scaled(l, P::set1(1.0) / r);
}
template <class P>
[[gnu::always_inline]] inline typename P::D lever_arm(typename P::D R, typename P::D overlap) {
  return R - P::set1(0.5) * overlap;
}

// The displacement of j's contact point relative to i's over the increment:
// dl - dt (a_i w_i + a_j w_j) x n = dl + [n]x (a_i theta_i + a_j theta_j), theta = dt w.
template <class P>
[[gnu::always_inline]] inline V3<P> contact_slip(const V3<P>& dl, const V3<P>& n, typename P::D arm_i,
                                                 const V3<P>& w_i, typename P::D arm_j, const V3<P>& w_j,
                                                 typename P::D dt) {
  const V3<P> spin = scaled(arm_i, w_i) + scaled(arm_j, w_j);
  return dl - scaled(dt, cross(spin, n));
}

// The pair's mean rotation about the normal over the increment, (dt / 2) (w_i + w_j) . n
// (half_dt = 0.5 dt, formed once by the caller).
template <class P>
[[gnu::always_inline]] inline typename P::D contact_twist(const V3<P>& w_i, const V3<P>& w_j, const V3<P>& n,
                                                          typename P::D half_dt) {
  return half_dt * dot(w_i + w_j, n);
}

// Rotates the stored tangential force with the contact frame: the minimal rotation taking
// n_old to n_new, then a twist by `twist` radians about n_new. Both are exact rotations, so
// |f_T| is preserved and f_T stays perpendicular to n. Linearised: d f_T = -n (f_T . dn) +
// twist n x f_T (libstiff's geometric terms).
//
// The rotation taking unit a to unit b, applied to v: v c + k x v + k (k.v) / (1 + c), with
// k = a x b, c = a.b (Rodrigues with (1 - c)/|k|^2 = 1/(1 + c)): no square root, no division by
// a vanishing |k|. Contacts never turn by anything near pi in one increment. The twist's cosine
// and sine by their series (exact to round-off for |twist| < 1e-3, where every quasi-static step
// is: it spares a sin and a cos per contact per step), products with the reciprocals of
// twist_series.hpp; every lane computes the series, and a lane beyond its range takes
// cos / sin in a scalar fix-up. A zero twist leaves the carried force as it is.
template <class P>
[[gnu::always_inline]] inline V3<P> carry_tangential(const V3<P>& ft, const V3<P>& n_old, const V3<P>& n_new,
                                                     typename P::D twist) {
  using D = typename P::D;
  const D one = P::set1(1.0);
  const V3<P> k = cross(n_old, n_new);
  const D c = dot(n_old, n_new);
  V3<P> f = (scaled(ft, c) + cross(k, ft)) + scaled(k, dot(k, ft) / (one + c));
  f = f - scaled(n_new, dot(n_new, f));  // remove round-off out of the tangent plane
  const D t2 = twist * twist;
  D ct = (one - P::set1(0.5) * t2) + t2 * t2 * P::set1(twist_series_inv24);
  D st = twist * ((one - t2 * P::set1(twist_series_inv6)) + t2 * t2 * P::set1(twist_series_inv120));
  const typename P::M turns = P::ne(twist, P::set1(0.0));
  const typename P::M large = P::but_not(turns, P::lt(t2, P::set1(1e-6)));
  if (P::any(large)) [[unlikely]] {
    double tw[P::W], cs[P::W], sn[P::W];
    P::to_array(twist, tw);
    P::to_array(ct, cs);
    P::to_array(st, sn);
    for (int l = 0; l < P::W; ++l)
      if ((P::bits(large) >> l) & 1u) {
        cs[l] = __builtin_cos(tw[l]);
        sn[l] = __builtin_sin(tw[l]);
      }
    ct = P::load(cs);
    st = P::load(sn);
  }
  const V3<P> twisted = scaled(f, ct) + scaled(cross(n_new, f), st);  // f is perpendicular to n_new
  return select<P>(turns, twisted, f);
}

}  // namespace dem
