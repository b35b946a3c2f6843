// The drift on eight particles per AVX-512 register (drift.hpp gives the operations, done here
// lane by lane in the same order, so bitwise drift_scalar's). The particle arrays hold (x, y, z)
// per particle: eight particles' vectors are three registers, turned into x, y and z registers
// by permutes (Avx512Pack::load3) and back (store3); the sweep's records by 8 x 8 transposes.
// Compiled with -mavx512f (libdem/CMakeLists.txt), called only when the CPU has it.
#include "libdem/engine/drift.hpp"
#include "libdem/force/simd/pack_avx512.hpp"

namespace dem::sweep {

DriftResult drift_avx512(const DriftInput& in, std::int64_t begin, std::int64_t end) {
  using P = Avx512Pack;
  using D = P::D;
  D Hi[9], H[9];
  for (int e = 0; e < 9; ++e) Hi[e] = P::set1(in.H_inv[e]), H[e] = P::set1(in.H[e]);
  const D dt = P::set1(in.dt), zero = P::set1(0.0);
  // Even and odd lanes of two registers: the kick factors of eight particles (kv, kw interleaved).
  const __m512i even = _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), odd = _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15);
  const bool spins = in.angular_velocity != nullptr;
  const bool friction = in.grain_stride == 16;
  D largest = zero, fastest = zero;
  std::int64_t a = begin;
  for (; a + 8 <= end; a += 8) {
    const D k0 = P::load(in.kick_factor + 2 * a), k1 = P::load(in.kick_factor + 2 * a + 8);
    const D kv = _mm512_permutex2var_pd(k0, even, k1);
    D v[3], f[3];
    P::load3(in.velocity + 3 * a, v[0], v[1], v[2]);
    P::load3(in.force + 3 * a, f[0], f[1], f[2]);
    for (int c = 0; c < 3; ++c) v[c] = _mm512_add_pd(v[c], _mm512_mul_pd(kv, f[c]));
    P::store3(in.velocity + 3 * a, v[0], v[1], v[2]);
    const D speed2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(v[0], v[0]), _mm512_mul_pd(v[1], v[1])),
                                   _mm512_mul_pd(v[2], v[2]));
    fastest = _mm512_max_pd(speed2, fastest);
    D w[3] = {zero, zero, zero};
    if (spins) {
      const D kw = _mm512_permutex2var_pd(k0, odd, k1);
      D t[3];
      P::load3(in.angular_velocity + 3 * a, w[0], w[1], w[2]);
      P::load3(in.torque + 3 * a, t[0], t[1], t[2]);
      for (int c = 0; c < 3; ++c) w[c] = _mm512_add_pd(w[c], _mm512_mul_pd(kw, t[c]));
      P::store3(in.angular_velocity + 3 * a, w[0], w[1], w[2]);
    }
    D s[3], s0[3];
    P::load3(in.position + 3 * a, s[0], s[1], s[2]);
    for (int r = 0; r < 3; ++r) {
      const D u = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(Hi[3 * r], v[0]), _mm512_mul_pd(Hi[3 * r + 1], v[1])),
                                _mm512_mul_pd(Hi[3 * r + 2], v[2]));
      s[r] = _mm512_add_pd(s[r], _mm512_mul_pd(dt, u));
    }
    P::store3(in.position + 3 * a, s[0], s[1], s[2]);
    P::load3(in.position_at_build + 3 * a, s0[0], s0[1], s0[2]);
    D d[3], e[3];
    for (int c = 0; c < 3; ++c) d[c] = _mm512_sub_pd(s[c], s0[c]);
    for (int r = 0; r < 3; ++r)
      e[r] = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(H[3 * r], d[0]), _mm512_mul_pd(H[3 * r + 1], d[1])),
                           _mm512_mul_pd(H[3 * r + 2], d[2]));
    const D moved = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(e[0], e[0]), _mm512_mul_pd(e[1], e[1])),
                                  _mm512_mul_pd(e[2], e[2]));
    largest = _mm512_max_pd(moved, largest);  // the second operand where `moved` is NaN
    // The records: lane l of column c is double c of particle a + l's record.
    const D R = P::load(in.radius + a);
    double* g = in.grain + static_cast<std::int64_t>(in.grain_stride) * a;
    D rows[8];
    if (friction) {
      P::transpose({s[0], s[1], s[2], R, v[0], v[1], v[2], zero}, rows);
      for (int l = 0; l < 8; ++l) P::store(g + 16 * l, rows[l]);
      P::transpose({w[0], w[1], w[2], zero, zero, zero, zero, zero}, rows);
      for (int l = 0; l < 8; ++l) P::store(g + 16 * l + 8, rows[l]);
    } else {
      P::transpose({s[0], s[1], s[2], R, zero, zero, zero, zero}, rows);
      for (int l = 0; l < 8; ++l) _mm256_storeu_pd(g + 4 * l, _mm512_castpd512_pd256(rows[l]));
    }
  }
  double moved[8], speed[8];
  P::to_array(largest, moved);
  P::to_array(fastest, speed);
  DriftResult result = drift_scalar(in, a, end);
  for (int l = 0; l < 8; ++l) {
    result.moved2 = result.moved2 < moved[l] ? moved[l] : result.moved2;
    result.speed2 = result.speed2 < speed[l] ? speed[l] : result.speed2;
  }
  return result;
}

}  // namespace dem::sweep
