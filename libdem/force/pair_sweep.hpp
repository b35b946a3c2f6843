#pragma once
// The pair sweep of the force routine as plain arrays in, plain arrays out: the interface
// between forces.cpp (which owns the State, the threads and the reductions) and the kernels
// compiled once per instruction set (pair_sweep_scalar.cpp, _avx2.cpp, _avx512.cpp), selected at
// run time by the CPU's features.
//
// Deliberately free of Eigen and of the standard library, as the law's headers it includes are:
// a TU compiled with -mavx512f must not define any inline function that another TU also defines
// (the linker keeps one copy, maybe the AVX-512 one, and a CPU without AVX-512 would then fault
// in, say, an Eigen operator).
//
// Every kernel computes the same operations in the same order on each pair (no FMA contraction,
// IEEE division and square root in every lane), so the scalar, AVX2 and AVX-512 kernels give
// bitwise the same pair forces, history and virial: which one the CPU selects changes the speed,
// never the result.
#include <cstdint>

#include "libdem/contact/hertz_mindlin.hpp"

namespace dem::sweep {

struct IdlePack {
  double gap, stamp;
};

struct Input {
  // Per pair (k): particles, periodic shift (3 int32 per pair).
  const std::int32_t* first;
  const std::int32_t* second;
  const std::int32_t* shift;
  // Per particle, one record of grain_stride doubles (64-byte aligned): reduced position s
  // (3), radius; with friction (stride 16) also velocity (3), 0, angular velocity (3), 0 x 5.
  // Frictionless, stride 4. Rows the wide kernels load whole and transpose: a pack of pairs
  // reads each particle's record in one or two cache lines, instead of one gather per
  // component (23 per pack of 8 pairs, slow on AMD).
  const double* grain;
  int grain_stride;
  // Per pair outputs: state.pair_forces (3 doubles for vectors; with friction, null when they are
  // left to pair_forces_*, the gather reading the record instead) ...
  double* force;
  double* normal;
  double* normal_force;
  double* overlap;
  double* distance;
  // ... and with friction the tangential history (read and advanced) and the gather's record of
  // each pair: 8 doubles, F, n x F, delta / 2, 0, in one 64-byte line (64-byte aligned; a pair
  // out of contact has zero F and n x F, and delta / 2 is then any finite value), so that the
  // gather's random reads of the second side touch one cache line per pair, not three.
  double* tangential_force;
  double* history_normal;
  std::uint8_t* sliding;
  double* gather_record;
  // With friction and the pair forces deferred, idle packs that cannot touch yet are skipped
  // (pair_kernel.hpp): per pack of the kernel's W pairs from pair k, at idle[k / W] (distinct
  // for any two packs of a sweep: they start at least W pairs apart), the smallest surface gap
  // r - (R_i + R_j) among its pairs when it was last found idle (else -1), and the gap budget
  // then; gap_budget bounds how much any listed pair's gap can have changed since the array was
  // cleared (the engine adds each step's bound). Null: every pack evaluated. One 16-byte entry a
  // pack, four packs a cache line (an entry per pair, as before, cost two lines a pack).
  IdlePack* idle;
  double gap_budget;
  // With friction, once the gather's schedule is made (GatherInput::core_schedule): per pair, 1
  // if its record was zeros then (a "skin" pair, left out of the core schedule), and per group of
  // four particles (i / 4) a flag the sweep sets when a skin pair of its particles touches, so
  // the gather goes back to the full schedule for the group. Null: not tracked.
  const std::uint8_t* skin;
  std::uint8_t* skin_active;
  // The increment; matrices row-major.
  double H[9];                // cell at the end of the increment
  double cell_increment[9];   // dH = H_end - H_start
  double dH_Hinv_dt[9];       // dH H^-1 dt
  double dt;
  // The law's constants, each a product formed once (HertzMindlin::factors).
  HertzMindlinFactors law;
};

// What one range of pairs gives back: the virial, (a, b) at 3a + b, the sum of (|l| F_a) n_b
// over the range (in eight interleaved partial sums, pair_kernel.hpp's Virial, the same in
// every kernel), and the largest stiffnesses of touching pairs.
struct ChunkResult {
  double virial[9];
  double max_normal_stiffness;
  double max_tangential_stiffness;
  std::int64_t skipped_packs;  // idle packs not evaluated (Input::idle)
};

// Sweeps pairs [begin, end). Friction: the tangential law and
// history; cell_moves: the cell's deformation enters the slip (dH != 0).
using Kernel = void (*)(const Input&, std::int64_t begin, std::int64_t end, bool friction,
                        bool cell_moves, ChunkResult& out);

void sweep_scalar(const Input&, std::int64_t, std::int64_t, bool, bool, ChunkResult&);
void sweep_avx2(const Input&, std::int64_t, std::int64_t, bool, bool, ChunkResult&);
void sweep_avx512(const Input&, std::int64_t, std::int64_t, bool, bool, ChunkResult&);

// Fills the pair-force outputs of pairs [begin, end) from the positions and, with friction, the
// tangential history the last sweep stored: bitwise what that sweep would have written. Reads
// grain, shift, tangential_force; writes force, normal, normal_force, overlap, distance.
using PairForcesKernel = void (*)(const Input&, std::int64_t begin, std::int64_t end, bool friction);
void pair_forces_scalar(const Input&, std::int64_t, std::int64_t, bool);
void pair_forces_avx2(const Input&, std::int64_t, std::int64_t, bool);
void pair_forces_avx512(const Input&, std::int64_t, std::int64_t, bool);

}  // namespace dem::sweep

namespace dem::sweep {

// The gather of the force routine (pass 2): each particle sums its pairs' F (+F as `second`, -F
// as `first`) and torques -arm (n x F), arm = R - delta / 2, in its adjacency order, so the sums
// are bitwise the same for any thread count. gather_avx2 does exactly the scalar sums with one
// (x, y, z) vector per AVX register: the same additions in the same order, bitwise the scalar
// result, without the scalar code's branch on the sign.
struct GatherInput {
  const std::int32_t* adjacency_offset;
  const std::int32_t* adjacency;  // pair index * 2 + (1 if the particle is `second`)
  const double* pair_force;       // 3 per pair (frictionless)
  const double* record;           // 8 per pair: F, n x F, delta / 2, 0 (friction; see Input)
  const double* radius;
  double* particle_force;         // 3 per particle
  double* particle_torque;        // 3 per particle (friction only)
  // The DEM step's second half-kick, done as each particle's sums are complete (null: none):
  // v += kick_factor[2 i] F, and with friction w += kick_factor[2 i + 1] T, as Engine::kick.
  const double* kick_factor;
  double* velocity;               // 3 per particle
  double* angular_velocity;       // 3 per particle (friction only)
  // With friction, the entries of each group of four particles (0-3, 4-7, ...) laid out in the
  // lockstep's order, entry s of particle q at schedule[schedule_offset[i / 4] + 4 s + q], a
  // particle's missing entries padded with pair index `record`'s last (a zero record): the
  // gather then reads its entries in a row with no test per entry (ForceWorkspace::schedule).
  // Each entry is scheduled_entry(pair, first): the pair's record offset in doubles (8 pair),
  // and bit 31 set when the particle is the pair's `first` (its force is -F): bit 31 is then the
  // sign bit of the entry's 64-bit broadcast, the flip the gather applies to F, and the offset
  // needs only a mask. Required with friction; without, the adjacency is read directly.
  const std::int32_t* schedule_offset;
  const std::int32_t* schedule;
  // The same for the entries of the core pairs alone (those whose record was not zeros when the
  // schedule was made), used for a group whose skin_active flag (Input::skin_active) is not set:
  // its skin pairs' records are still zeros, and leaving zeros out of a sum changes no bit (the
  // sums start at +0 and are never -0). The skin is about a third of a dense packing's entries.
  const std::int32_t* core_schedule_offset;
  const std::int32_t* core_schedule;
  const std::uint8_t* skin_active;
};

// A schedule entry (GatherInput::schedule) of `pair` for its `first` particle or its `second`,
// and back to the record's offset; pairs below max_scheduled_pairs.
inline constexpr std::int64_t max_scheduled_pairs = std::int64_t{1} << 28;
inline constexpr std::uint32_t scheduled_first_bit = 0x80000000u;
inline std::int32_t scheduled_entry(std::int64_t pair, bool first) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(pair) << 3 | (first ? scheduled_first_bit : 0u));
}
inline std::uint32_t scheduled_offset(std::int32_t entry) { return static_cast<std::uint32_t>(entry) & ~scheduled_first_bit; }

// Particles [begin, end), begin a multiple of 4 with friction (a schedule group's first).
void gather_avx2(const GatherInput&, std::int64_t begin, std::int64_t end, bool friction);

}  // namespace dem::sweep
