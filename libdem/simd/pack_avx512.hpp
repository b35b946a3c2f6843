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
  static D shift(const std::int32_t* shifts, std::int64_t k, int c) {
    const __m256i idx = _mm256_add_epi32(_mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21), _mm256_set1_epi32(c));
    return _mm512_cvtepi32_pd(_mm256_i32gather_epi32(reinterpret_cast<const int*>(shifts + 3 * k), idx, 4));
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
  // Eight records of 8 doubles from 8 packs (an 8 x 8 transpose): unpack pairs of columns,
  // then gather 128-bit blocks twice.
  static void store_records(double* p, const D (&c)[8]) {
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
        _mm512_storeu_pd(p + 8 * pair, _mm512_shuffle_f64x2(u[2 * o + s], u[4 + 2 * o + s], 0x88));
        _mm512_storeu_pd(p + 8 * (pair + 4), _mm512_shuffle_f64x2(u[2 * o + s], u[4 + 2 * o + s], 0xDD));
      }
  }
  static void store_flags(std::uint8_t* p, M m) {
    for (int l = 0; l < W; ++l) p[l] = (m >> l) & 1u;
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
