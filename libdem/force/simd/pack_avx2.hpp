#pragma once
// Four lanes in AVX2 registers (ymm): the pack pair_sweep_avx2.cpp runs the pair kernel on.
// Same interface as ScalarPack (pack_scalar.hpp); anonymous namespace for the same reason.
#include <immintrin.h>

#include <cstdint>

namespace {

struct Avx2Pack {
  static constexpr int W = 4;
  using D = __m256d;
  using M = __m256d;  // all-ones / all-zeros lanes
  using I = __m128i;

  static D set1(double x) { return _mm256_set1_pd(x); }
  static D load(const double* p) { return _mm256_loadu_pd(p); }
  static void store(double* p, D x) { _mm256_storeu_pd(p, x); }
  static I load_index(const std::int32_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
  static I times3(I i) { return _mm_add_epi32(_mm_slli_epi32(i, 1), i); }
  static D gather(const double* base, I idx) { return _mm256_i32gather_pd(base, idx, 8); }
  static void shift3(const std::int32_t* shifts, std::int64_t k, D& x, D& y, D& z) {
    const std::int32_t* s = shifts + 3 * k;
    x = _mm256_cvtepi32_pd(_mm_setr_epi32(s[0], s[3], s[6], s[9]));
    y = _mm256_cvtepi32_pd(_mm_setr_epi32(s[1], s[4], s[7], s[10]));
    z = _mm256_cvtepi32_pd(_mm_setr_epi32(s[2], s[5], s[8], s[11]));
  }
  // Columns 0..N-1 (N = 4 or 8) of the records of particles idx[0..3], `stride` doubles apart:
  // row loads and 4 x 4 transposes, no gathers.
  template <int N>
  static void columns(const double* base, int stride, const std::int32_t* idx, D (&c)[N]) {
    static_assert(N == 4 || N == 8);
    const double* row[4];
    for (int l = 0; l < 4; ++l) row[l] = base + static_cast<std::int64_t>(stride) * idx[l];
    for (int h = 0; h < N / 4; ++h) {
      const D r0 = _mm256_loadu_pd(row[0] + 4 * h), r1 = _mm256_loadu_pd(row[1] + 4 * h);
      const D r2 = _mm256_loadu_pd(row[2] + 4 * h), r3 = _mm256_loadu_pd(row[3] + 4 * h);
      const D t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
      const D t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
      c[4 * h] = _mm256_permute2f128_pd(t0, t2, 0x20);
      c[4 * h + 1] = _mm256_permute2f128_pd(t1, t3, 0x20);
      c[4 * h + 2] = _mm256_permute2f128_pd(t0, t2, 0x31);
      c[4 * h + 3] = _mm256_permute2f128_pd(t1, t3, 0x31);
    }
  }
  // 12 doubles x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3 <-> three packs: two blends and one
  // lane permute per pack.
  static void load3(const double* p, D& x, D& y, D& z) {
    const D a = _mm256_loadu_pd(p), b = _mm256_loadu_pd(p + 4), c = _mm256_loadu_pd(p + 8);
    x = _mm256_permute4x64_pd(_mm256_blend_pd(_mm256_blend_pd(a, b, 0b0100), c, 0b0010), 0b01101100);
    y = _mm256_permute4x64_pd(_mm256_blend_pd(_mm256_blend_pd(a, b, 0b1001), c, 0b0100), 0b10110001);
    z = _mm256_permute4x64_pd(_mm256_blend_pd(_mm256_blend_pd(a, b, 0b0010), c, 0b1001), 0b11000110);
  }
  static void store3(double* p, D x, D y, D z) {
    const D px = _mm256_permute4x64_pd(x, 0b01101100);  // x0 x3 x2 x1
    const D py = _mm256_permute4x64_pd(y, 0b10110001);  // y1 y0 y3 y2
    const D pz = _mm256_permute4x64_pd(z, 0b11000110);  // z2 z1 z0 z3
    _mm256_storeu_pd(p, _mm256_blend_pd(_mm256_blend_pd(px, py, 0b0010), pz, 0b0100));
    _mm256_storeu_pd(p + 4, _mm256_blend_pd(_mm256_blend_pd(py, pz, 0b0010), px, 0b0100));
    _mm256_storeu_pd(p + 8, _mm256_blend_pd(_mm256_blend_pd(pz, px, 0b0010), py, 0b0100));
  }
  // Four records of 8 doubles from 8 packs: two 4 x 4 transposes (cols 0..3, cols 4..7).
  static void store_records(double* p, const D (&c)[8]) {
    for (int h = 0; h < 2; ++h) {
      const D t0 = _mm256_unpacklo_pd(c[4 * h], c[4 * h + 1]), t1 = _mm256_unpackhi_pd(c[4 * h], c[4 * h + 1]);
      const D t2 = _mm256_unpacklo_pd(c[4 * h + 2], c[4 * h + 3]), t3 = _mm256_unpackhi_pd(c[4 * h + 2], c[4 * h + 3]);
      _mm256_storeu_pd(p + 4 * h, _mm256_permute2f128_pd(t0, t2, 0x20));
      _mm256_storeu_pd(p + 8 + 4 * h, _mm256_permute2f128_pd(t1, t3, 0x20));
      _mm256_storeu_pd(p + 16 + 4 * h, _mm256_permute2f128_pd(t0, t2, 0x31));
      _mm256_storeu_pd(p + 24 + 4 * h, _mm256_permute2f128_pd(t1, t3, 0x31));
    }
  }
  static void store_zero_records(double* p) {
    for (int h = 0; h < 8; ++h) _mm256_storeu_pd(p + 4 * h, _mm256_setzero_pd());
  }
  static bool any_set(const double* p) {
    const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
    const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 4));
    const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 8));
    const __m256i x = _mm256_or_si256(_mm256_or_si256(a, b), c);
    return !_mm256_testz_si256(x, x);
  }
  // As Avx512Pack::store_flags, four bytes in one store.
  static void store_flags(std::uint8_t* p, M m) {
    std::uint32_t x = (static_cast<std::uint32_t>(_mm256_movemask_pd(m)) * 0x01010101u) & 0x08040201u;
    x = ((x + 0x7f7f7f7fu) & 0x80808080u) >> 7;
    __builtin_memcpy(p, &x, 4);
  }
  static void to_array(D x, double* out) { _mm256_storeu_pd(out, x); }

  static D sqrt(D x) { return _mm256_sqrt_pd(x); }
  static D max(D a, D b) { return _mm256_max_pd(a, b); }
  static M gt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
  static M lt(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static M ne(D a, D b) { return _mm256_cmp_pd(a, b, _CMP_NEQ_UQ); }
  static M both(M a, M b) { return _mm256_and_pd(a, b); }
  static M but_not(M a, M b) { return _mm256_andnot_pd(b, a); }
  static bool any(M m) { return _mm256_movemask_pd(m) != 0; }
  static unsigned bits(M m) { return static_cast<unsigned>(_mm256_movemask_pd(m)); }
  static D select(M m, D a, D b) { return _mm256_blendv_pd(b, a, m); }
};

}  // namespace
