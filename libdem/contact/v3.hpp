#pragma once
// A 3-vector over a number type P (P::D: one double, or a SIMD pack of W doubles, one contact
// per lane), the vocabulary the contact law is written in (hertz_mindlin.hpp, kinematics.hpp).
// Every operation is the plain left-to-right arithmetic (a dot product sums x, y, z in that
// order, as Eigen's fixed-size dot does), so one expression gives the same bits in every lane
// width. P provides, as static functions: set1, sqrt, select(m, a, b) (m ? a : b per lane),
// gt, lt, ne, both, but_not, any, bits, to_array, load and the lane count W; real.hpp is the one
// for plain doubles, libdem/force/simd/pack_*.hpp are the SIMD ones.
//
// No Eigen and no standard library: the SIMD kernels include it from TUs compiled with their own
// instruction sets, and templates on P are instantiated there only on the kernels' own
// (anonymous-namespace) packs, so no machine code is shared between differently compiled TUs.
namespace dem {

template <class P>
struct V3 {
  typename P::D x, y, z;
};

template <class P>
[[gnu::always_inline]] inline V3<P> operator+(const V3<P>& a, const V3<P>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class P>
[[gnu::always_inline]] inline V3<P> operator-(const V3<P>& a, const V3<P>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class P>
[[gnu::always_inline]] inline V3<P> scaled(typename P::D s, const V3<P>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class P>
[[gnu::always_inline]] inline V3<P> scaled(const V3<P>& a, typename P::D s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class P>
[[gnu::always_inline]] inline typename P::D dot(const V3<P>& a, const V3<P>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class P>
[[gnu::always_inline]] inline V3<P> cross(const V3<P>& a, const V3<P>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class P>
[[gnu::always_inline]] inline V3<P> select(typename P::M m, const V3<P>& a, const V3<P>& b) {
  return {P::select(m, a.x, b.x), P::select(m, a.y, b.y), P::select(m, a.z, b.z)};
}
template <class P>
[[gnu::always_inline]] inline V3<P> zero3() {
  return {P::set1(0.0), P::set1(0.0), P::set1(0.0)};
}

}  // namespace dem
