#pragma once
// Eight lanes in AVX-512 registers (zmm): the pack pair_sweep_avx512.cpp runs the pair kernel
// on. Only AVX-512F and AVX2 instructions. Same interface as ScalarPack (pack_scalar.hpp);
// anonymous namespace for the same reason.
#include <immintrin.h>

#include <cstdint>

namespace {

struct Avx512Pack {
  static constexpr int W = 8;
  using D = __m512d;
  using M = __mmask8;
  using I = __m256i;

  static D set1(double x) { return _mm512_set1_pd(x); }
  static D load(const double* p) { return _mm512_loadu_pd(p); }
  static void store(double* p, D x) { _mm512_storeu_pd(p, x); }
  static I load_index(const std::int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
  static I times3(I i) { return _mm256_add_epi32(_mm256_slli_epi32(i, 1), i); }
  static D gather(const double* base, I idx) { return _mm512_i32gather_pd(idx, base, 8); }
  // The 24 int32 shifts of pairs k .. k + 7 (x y z each) from two loads and three permutes.
  static void shift3(const std::int32_t* shifts, std::int64_t k, D& x, D& y, D& z) {
    const __m512i a = _mm512_loadu_si512(shifts + 3 * k);
    const __m512i b = _mm512_castsi256_si512(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(shifts + 3 * k + 16)));
    auto component = [&](int c) {
      const __m512i idx = _mm512_add_epi32(
          _mm512_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21, 0, 0, 0, 0, 0, 0, 0, 0), _mm512_set1_epi32(c));
      return _mm512_cvtepi32_pd(_mm512_castsi512_si256(_mm512_permutex2var_epi32(a, idx, b)));
    };
    x = component(0);
    y = component(1);
    z = component(2);
  }
  // Columns 0..N-1 (N = 4 or 8) of the records of particles idx[0..7], `stride` doubles apart:
  // row loads and a transpose, no gathers (slow on AMD).
  template <int N>
  static void columns(const double* base, int stride, const std::int32_t* idx, D (&c)[N]) {
    static_assert(N == 4 || N == 8);
    const double* row[8];
    for (int l = 0; l < 8; ++l) row[l] = base + static_cast<std::int64_t>(stride) * idx[l];
    if constexpr (N == 8) {
      D r[8];
      for (int l = 0; l < 8; ++l) r[l] = _mm512_loadu_pd(row[l]);
      transpose(r, c);
    } else {
      // Rows l and l + 4 in the two halves of one register, then the 4 x 4 transpose in each.
      D z[4];
      for (int l = 0; l < 4; ++l)
        z[l] = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(row[l])), _mm256_loadu_pd(row[l + 4]), 1);
      const D t0 = _mm512_unpacklo_pd(z[0], z[1]), t1 = _mm512_unpackhi_pd(z[0], z[1]);
      const D t2 = _mm512_unpacklo_pd(z[2], z[3]), t3 = _mm512_unpackhi_pd(z[2], z[3]);
      const __m512i low = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), high = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
      c[0] = _mm512_permutex2var_pd(t0, low, t2);
      c[1] = _mm512_permutex2var_pd(t1, low, t3);
      c[2] = _mm512_permutex2var_pd(t0, high, t2);
      c[3] = _mm512_permutex2var_pd(t1, high, t3);
    }
  }
  // 24 doubles x0 y0 z0 x1 ... z7 <-> three packs, by two-source permutes (no gathers, no
  // scatters, which are slow on AMD).
  static void load3(const double* p, D& x, D& y, D& z) {
    const D a = _mm512_loadu_pd(p), b = _mm512_loadu_pd(p + 8), c = _mm512_loadu_pd(p + 16);
    const D tx = _mm512_permutex2var_pd(a, _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), b);
    const D ty = _mm512_permutex2var_pd(a, _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), b);
    const D tz = _mm512_permutex2var_pd(a, _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), b);
    x = _mm512_permutex2var_pd(tx, _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13), c);
    y = _mm512_permutex2var_pd(ty, _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14), c);
    z = _mm512_permutex2var_pd(tz, _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15), c);
  }
  static void store3(double* p, D x, D y, D z) {
    const D ta = _mm512_permutex2var_pd(x, _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10), y);
    const D tb = _mm512_permutex2var_pd(x, _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5), y);
    const D tc = _mm512_permutex2var_pd(x, _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0), y);
    _mm512_storeu_pd(p, _mm512_permutex2var_pd(ta, _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7), z));
    _mm512_storeu_pd(p + 8, _mm512_permutex2var_pd(tb, _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7), z));
    _mm512_storeu_pd(p + 16, _mm512_permutex2var_pd(tc, _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15), z));
  }
  // An 8 x 8 transpose: out[a] lane b = in[b] lane a. Unpack pairs of rows, then gather
  // 128-bit blocks twice.
  static void transpose(const D (&c)[8], D (&out)[8]) {
    D t[8], u[8];
    for (int a = 0; a < 4; ++a) {
      t[2 * a] = _mm512_unpacklo_pd(c[2 * a], c[2 * a + 1]);      // pairs 0 2 4 6 of cols 2a, 2a+1
      t[2 * a + 1] = _mm512_unpackhi_pd(c[2 * a], c[2 * a + 1]);  // pairs 1 3 5 7
    }
    for (int h = 0; h < 2; ++h)      // h = 0: cols 0..3, h = 1: cols 4..7
      for (int o = 0; o < 2; ++o) {  // o = 0: even pairs, 1: odd pairs
        const D a = t[4 * h + o], b = t[4 * h + 2 + o];
        u[4 * h + 2 * o] = _mm512_shuffle_f64x2(a, b, 0x88);      // pairs o, o + 4
        u[4 * h + 2 * o + 1] = _mm512_shuffle_f64x2(a, b, 0xDD);  // pairs o + 2, o + 6
      }
    // u[2 o + s] holds cols 0..3 of pairs (o + 2 s, o + 2 s + 4); u[4 + 2 o + s] cols 4..7.
    for (int o = 0; o < 2; ++o)
      for (int s = 0; s < 2; ++s) {
        const int pair = o + 2 * s;
        out[pair] = _mm512_shuffle_f64x2(u[2 * o + s], u[4 + 2 * o + s], 0x88);
        out[pair + 4] = _mm512_shuffle_f64x2(u[2 * o + s], u[4 + 2 * o + s], 0xDD);
      }
  }
  // Eight records of 8 doubles from 8 packs: record l is lane l of c[0..7].
  static void store_records(double* p, const D (&c)[8]) {
    D rows[8];
    transpose(c, rows);
    for (int l = 0; l < 8; ++l) _mm512_storeu_pd(p + 8 * l, rows[l]);
  }
  // Byte l = bit l of m, all eight in one store: m copied to every byte, byte l keeps its bit l,
  // and adding 0x7f to a byte carries into its top bit exactly when that bit was set.
  // W records of 8 zeros.
  static void store_zero_records(double* p) {
    for (int l = 0; l < 8; ++l) _mm512_storeu_pd(p + 8 * l, _mm512_setzero_pd());
  }
  // Whether any of the 3 W doubles at p has a bit set (-0 counts: a test that may only send a
  // pack to the full law, never keep one from it).
  static bool any_set(const double* p) {
    const __m512i a = _mm512_loadu_si512(p), b = _mm512_loadu_si512(p + 8), c = _mm512_loadu_si512(p + 16);
    const __m512i x = _mm512_or_si512(_mm512_or_si512(a, b), c);
    return _mm512_test_epi64_mask(x, x) != 0;
  }
  static void store_flags(std::uint8_t* p, M m) {
    std::uint64_t x = (static_cast<std::uint64_t>(m) * 0x0101010101010101ull) & 0x8040201008040201ull;
    x = ((x + 0x7f7f7f7f7f7f7f7full) & 0x8080808080808080ull) >> 7;
    __builtin_memcpy(p, &x, 8);  // little-endian: byte l is pair k + l
  }
  static void to_array(D x, double* out) { _mm512_storeu_pd(out, x); }

  static D sqrt(D x) { return _mm512_sqrt_pd(x); }
  static D max(D a, D b) { return _mm512_max_pd(a, b); }
  static M gt(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ); }
  static M lt(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
  static M ne(D a, D b) { return _mm512_cmp_pd_mask(a, b, _CMP_NEQ_UQ); }  // true for NaN, as !=
  static M both(M a, M b) { return static_cast<M>(a & b); }
  static M but_not(M a, M b) { return static_cast<M>(a & ~b); }
  static bool any(M m) { return m != 0; }
  static unsigned bits(M m) { return m; }
  static D select(M m, D a, D b) { return _mm512_mask_blend_pd(m, b, a); }
};

}  // namespace
