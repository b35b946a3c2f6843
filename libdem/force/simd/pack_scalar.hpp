#pragma once
// One lane: the scalar "pack" the pair kernel runs on without SIMD, and for the pairs left over
// at the end of a chunk by the wide kernels. Plain C++ on doubles.
//
// In an anonymous namespace on purpose: every pair_sweep_*.cpp includes this header, each
// compiled with its own -m flags, and a shared inline function would let the linker pick one
// TU's (maybe AVX-512) machine code for all of them.
#include <cstdint>

namespace {

struct ScalarPack {
  static constexpr int W = 1;
  using D = double;         // W doubles
  using M = bool;           // W lane flags
  using I = std::int32_t;   // W particle indices

  static D set1(double x) { return x; }
  static D load(const double* p) { return *p; }
  static void store(double* p, D x) { *p = x; }
  static I load_index(const std::int32_t* p) { return *p; }
  static I times3(I i) { return 3 * i; }
  static D gather(const double* base, I idx) { return base[idx]; }
  // The integer periodic shifts of pairs k.. (3 per pair), as doubles.
  static void shift3(const std::int32_t* shifts, std::int64_t k, D& x, D& y, D& z) {
    x = static_cast<double>(shifts[3 * k]);
    y = static_cast<double>(shifts[3 * k + 1]);
    z = static_cast<double>(shifts[3 * k + 2]);
  }
  // N consecutive doubles of the record of particle idx[0] (records `stride` doubles apart):
  // column c of the rows the wide packs transpose.
  template <int N>
  static void columns(const double* base, int stride, const std::int32_t* idx, D (&c)[N]) {
    const double* row = base + static_cast<std::int64_t>(stride) * idx[0];
    for (int f = 0; f < N; ++f) c[f] = row[f];
  }
  // W consecutive (x, y, z) triples to three packs and back.
  static void load3(const double* p, D& x, D& y, D& z) { x = p[0]; y = p[1]; z = p[2]; }
  static void store3(double* p, D x, D y, D z) { p[0] = x; p[1] = y; p[2] = z; }
  // W records of 8 doubles from 8 packs: record l is lane l of cols[0..7].
  static void store_records(double* p, const D (&cols)[8]) {
    for (int c = 0; c < 8; ++c) p[c] = cols[c];
  }
  static void store_zero_records(double* p) {
    for (int f = 0; f < 8; ++f) p[f] = 0.0;
  }
  // Whether any of the 3 doubles at p has a bit set (-0 counts; Avx512Pack::any_set).
  static bool any_set(const double* p) {
    std::uint64_t bits = 0;
    for (int c = 0; c < 3; ++c) {
      std::uint64_t b;
      __builtin_memcpy(&b, p + c, 8);
      bits |= b;
    }
    return bits != 0;
  }
  static void store_flags(std::uint8_t* p, M m) { *p = m ? 1 : 0; }
  static void to_array(D x, double* out) { out[0] = x; }

  static D sqrt(D x) { return __builtin_sqrt(x); }
  static D max(D a, D b) { return a > b ? a : b; }
  static M gt(D a, D b) { return a > b; }
  static M lt(D a, D b) { return a < b; }
  static M ne(D a, D b) { return a != b; }
  static M both(M a, M b) { return a && b; }
  static M but_not(M a, M b) { return a && !b; }
  static bool any(M m) { return m; }
  static unsigned bits(M m) { return m ? 1u : 0u; }
  static D select(M m, D a, D b) { return m ? a : b; }  // m ? a : b per lane
};

}  // namespace
