// The force routine's gather (pair_sweep.hpp) with each particle's force and torque in one AVX
// register (x, y, z, unused): per pair one load, one sign flip and one add for the force, one
// load, one multiply and one subtract for the torque, all from the pair's one 64-byte record
// with friction. The fourth lane carries whatever follows in memory and is never stored. The arithmetic is the scalar gather's
// (forces.cpp), lane by lane, so the result is bitwise the same. Compiled with -mavx2 only
// (libdem/CMakeLists.txt), called only when the CPU has AVX2.
#include <immintrin.h>

#include "libdem/force/pair_sweep.hpp"

namespace dem::sweep {

namespace {

// The second half-kick of particle i from its new force and torque: v + (kv F), lane by lane,
// as Engine::kick.
template <bool Friction>
inline void kick(const GatherInput& g, __m256i xyz, std::int64_t i, __m256d f, __m256d t) {
  double* v = g.velocity + 3 * i;
  _mm256_maskstore_pd(v, xyz, _mm256_add_pd(_mm256_maskload_pd(v, xyz), _mm256_mul_pd(_mm256_set1_pd(g.kick_factor[2 * i]), f)));
  if constexpr (Friction) {
    double* w = g.angular_velocity + 3 * i;
    _mm256_maskstore_pd(w, xyz, _mm256_add_pd(_mm256_maskload_pd(w, xyz), _mm256_mul_pd(_mm256_set1_pd(g.kick_factor[2 * i + 1]), t)));
  }
}

template <bool Friction>
void gather_range(const GatherInput& g, std::int64_t begin, std::int64_t end) {
  // Lanes x, y, z of a Vec3: never reads the 4th double, which may be past the array's end.
  // (Made here, not as a global: a global's initialiser would run AVX code on any CPU.)
  const __m256i xyz = _mm256_setr_epi64x(-1, -1, -1, 0);
  for (std::int64_t i = begin; i < end; ++i) {
    __m256d f = _mm256_setzero_pd(), t = _mm256_setzero_pd();
    const __m256d R = _mm256_set1_pd(g.radius[i]);
    for (std::int32_t e = g.adjacency_offset[i]; e < g.adjacency_offset[i + 1]; ++e) {
      const std::int32_t k = g.adjacency[e] >> 1;
      // F acts on `second`, -F on `first`: flip the sign bits for `first` (exactly -F), with no
      // branch on which side the particle is.
      const long long first_side = static_cast<long long>(~g.adjacency[e] & 1) << 63;
      const __m256d flip = _mm256_castsi256_pd(_mm256_set1_epi64x(first_side));
      if constexpr (Friction) {
        const double* r = g.record + 8 * k;  // F (0..2), n x F (3..5), delta / 2 (6)
        f = _mm256_add_pd(f, _mm256_xor_pd(_mm256_loadu_pd(r), flip));
        const __m256d arm = _mm256_sub_pd(R, _mm256_broadcast_sd(r + 6));
        t = _mm256_sub_pd(t, _mm256_mul_pd(arm, _mm256_loadu_pd(r + 3)));
      } else {
        f = _mm256_add_pd(f, _mm256_xor_pd(_mm256_maskload_pd(g.pair_force + 3 * k, xyz), flip));
      }
    }
    _mm256_maskstore_pd(g.particle_force + 3 * i, xyz, f);
    if constexpr (Friction) _mm256_maskstore_pd(g.particle_torque + 3 * i, xyz, t);
    if (g.kick_factor) kick<Friction>(g, xyz, i, f, t);
  }
}

// Four (x, y, z, any) vectors <-> the 12 doubles x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3.
inline void pack4(const __m256d (&v)[4], __m256d (&out)[3]) {
  out[0] = _mm256_blend_pd(v[0], _mm256_permute4x64_pd(v[1], _MM_SHUFFLE(0, 0, 0, 0)), 0b1000);
  out[1] = _mm256_blend_pd(_mm256_permute4x64_pd(v[1], _MM_SHUFFLE(0, 0, 2, 1)),
                           _mm256_permute4x64_pd(v[2], _MM_SHUFFLE(1, 0, 0, 0)), 0b1100);
  out[2] = _mm256_blend_pd(_mm256_permute4x64_pd(v[3], _MM_SHUFFLE(2, 1, 0, 0)),
                           _mm256_permute4x64_pd(v[2], _MM_SHUFFLE(2, 2, 2, 2)), 0b0001);
}

inline void store_packed(double* p, const __m256d (&v)[4]) {
  __m256d packed[3];
  pack4(v, packed);
  for (int r = 0; r < 3; ++r) _mm256_storeu_pd(p + 4 * r, packed[r]);
}

// p[c] = p[c] + increment: the four particles' 12 doubles, each with its own increment.
inline void add_packed(double* p, const __m256d (&increment)[4]) {
  __m256d packed[3];
  pack4(increment, packed);
  for (int r = 0; r < 3; ++r) _mm256_storeu_pd(p + 4 * r, _mm256_add_pd(_mm256_loadu_pd(p + 4 * r), packed[r]));
}

// The end of a group of four particles i .. i + 3: their force (and torque) stored, and the
// second half-kick from them (GatherInput::kick_factor). The four particles' vectors are 12
// consecutive doubles of each array: packed into three registers and stored whole (masked stores
// are slow on AMD).
template <bool Friction>
inline void finish_group(const GatherInput& g, std::int64_t i, const __m256d (&f)[4], const __m256d (&t)[4]) {
  store_packed(g.particle_force + 3 * i, f);
  if constexpr (Friction) store_packed(g.particle_torque + 3 * i, t);
  if (!g.kick_factor) return;
  __m256d dv[4], dw[4];
  for (int q = 0; q < 4; ++q) {
    dv[q] = _mm256_mul_pd(_mm256_set1_pd(g.kick_factor[2 * (i + q)]), f[q]);
    if constexpr (Friction) dw[q] = _mm256_mul_pd(_mm256_set1_pd(g.kick_factor[2 * (i + q) + 1]), t[q]);
  }
  add_packed(g.velocity + 3 * i, dv);
  if constexpr (Friction) add_packed(g.angular_velocity + 3 * i, dw);
}

// Without friction: four particles at a time, their entries in lockstep: four independent
// chains of additions in flight instead of one, and one loop exit (a mispredicted branch) per four
// particles instead of per particle. A particle whose entries have run out adds zeros, which
// leave its sums bitwise unchanged (they start at +0 and are never -0), so each particle's result
// is gather_range's exactly.
void gather_range4(const GatherInput& g, std::int64_t begin, std::int64_t end) {
  alignas(64) static const double zero_force[4] = {};
  const __m256i xyz = _mm256_setr_epi64x(-1, -1, -1, 0);
  std::int64_t i = begin;
  for (; i + 4 <= end; i += 4) {
    std::int32_t first[4], stop[4], longest = 0;
    __m256d f[4];
    for (int q = 0; q < 4; ++q) {
      first[q] = g.adjacency_offset[i + q];
      stop[q] = g.adjacency_offset[i + q + 1];
      longest = stop[q] - first[q] > longest ? stop[q] - first[q] : longest;
      f[q] = _mm256_setzero_pd();
    }
    for (std::int32_t s = 0; s < longest; ++s)
      for (int q = 0; q < 4; ++q) {
        const bool live = first[q] + s < stop[q];
        const std::int32_t entry = g.adjacency[live ? first[q] + s : 0];  // entry 0 exists: longest > 0
        const long long first_side = live ? static_cast<long long>(~entry & 1) << 63 : 0;
        const __m256d flip = _mm256_castsi256_pd(_mm256_set1_epi64x(first_side));
        const double* r = live ? g.pair_force + 3 * static_cast<std::int64_t>(entry >> 1) : zero_force;
        f[q] = _mm256_add_pd(f[q], _mm256_xor_pd(_mm256_maskload_pd(r, xyz), flip));
      }
    finish_group<false>(g, i, f, f);
  }
  gather_range<false>(g, i, end);
}

// With friction, the same lockstep on the schedule (GatherInput::schedule): each group's
// entries in a row, in adjacency order per particle, a particle's missing ones pointing at the
// zero record (which adds -0 to F, flipped as a `first` side, and -(R - 0) * 0 to the torque: the
// sums unchanged), so no test, no branch and no second index per entry. Particles [begin, end),
// begin a multiple of 4.
void gather_scheduled(const GatherInput& g, std::int64_t begin, std::int64_t end) {
  const __m256d sign = _mm256_set1_pd(-0.0);
  const double* const record = g.record;
  std::int64_t i = begin;
  for (; i + 4 <= end; i += 4) {
    __m256d f[4], t[4], R[4];
    for (int q = 0; q < 4; ++q) {
      f[q] = t[q] = _mm256_setzero_pd();
      R[q] = _mm256_set1_pd(g.radius[i + q]);
    }
    // The core entries alone while no skin pair of the group touches (GatherInput::core_schedule).
    const bool full = g.skin_active[i / 4] != 0;
    const std::int32_t* const schedule = full ? g.schedule : g.core_schedule;
    const std::int32_t* const offset = full ? g.schedule_offset : g.core_schedule_offset;
    const std::int32_t* entry = schedule + offset[i / 4];
    const std::int32_t* const stop = schedule + offset[i / 4 + 1];
    for (; entry < stop; entry += 4)
      for (int q = 0; q < 4; ++q) {
        // F acts on `second`, -F on `first`: the sign bits flipped by the entry's bit 31, which
        // the entry's broadcast puts in every 64-bit lane's sign bit (scheduled_entry).
        // (The broadcast as a float load: one load, no shuffle.)
        const __m256 bits = _mm256_broadcast_ss(reinterpret_cast<const float*>(entry + q));
        const __m256d flip = _mm256_and_pd(_mm256_castps_pd(bits), sign);
        const double* r = record + scheduled_offset(entry[q]);
        f[q] = _mm256_add_pd(f[q], _mm256_xor_pd(_mm256_loadu_pd(r), flip));
        const __m256d arm = _mm256_sub_pd(R[q], _mm256_broadcast_sd(r + 6));
        t[q] = _mm256_sub_pd(t[q], _mm256_mul_pd(arm, _mm256_loadu_pd(r + 3)));
      }
    finish_group<true>(g, i, f, t);
  }
  gather_range<true>(g, i, end);
}

}  // namespace

void gather_avx2(const GatherInput& g, std::int64_t begin, std::int64_t end, bool friction) {
  if (friction) gather_scheduled(g, begin, end);
  else gather_range4(g, begin, end);
}

}  // namespace dem::sweep
