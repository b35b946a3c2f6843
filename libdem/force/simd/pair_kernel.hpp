#pragma once
// The pair sweep on W pairs at once over a "pack" P (pack_scalar.hpp, pack_avx2.hpp,
// pack_avx512.hpp): P::D holds W doubles, one pair per lane. Included only by the
// pair_sweep_*.cpp, each compiled for its instruction set.
//
// The law is not here: pairs_at moves the data (loads, transposes, stores, the gather's record,
// idle packs, the skin marks, the virial) and calls the contact law's templates
// (libdem/contact/hertz_mindlin.hpp, kinematics.hpp) on P, the same expressions the scalar law
// and libstiff instantiate on doubles, so every lane computes what the scalar law computes.
// What differs is control flow: all lanes run every branch of the law and keep their own by
// select() —
//   - a pair not touching computes garbage (NaN from the square root of a negative overlap)
//     and stores the zeros the law's early return would have stored;
//   - a new contact (no stored normal) computes a carry of a zero force and discards it;
//   - the twist's cosine and sine: the series in every lane, a lane beyond its range (never in
//     a quasi-static run) from one scalar fix-up (carry_tangential).
// Templates only (every instantiation involves an anonymous-namespace pack, so none is shared
// between the differently compiled TUs).
#include "libdem/force/pair_sweep.hpp"
#include "libdem/force/simd/pack_scalar.hpp"

namespace dem::sweep {

template <class P> inline V3<P> load3(const double* p) {
  V3<P> v;
  P::load3(p, v.x, v.y, v.z);
  return v;
}
template <class P> inline void store3(double* p, const V3<P>& v) { P::store3(p, v.x, v.y, v.z); }

// A 3 x 3 matrix broadcast to every lane; m v sums each row left to right, as Eigen's
// fixed-size product does.
template <class P>
struct M3 {
  typename P::D e[9];
  static M3 of(const double* row_major) {
    M3 m;
    for (int a = 0; a < 9; ++a) m.e[a] = P::set1(row_major[a]);
    return m;
  }
  V3<P> operator*(const V3<P>& v) const {
    return {e[0] * v.x + e[1] * v.y + e[2] * v.z, e[3] * v.x + e[4] * v.y + e[5] * v.z,
            e[6] * v.x + e[7] * v.y + e[8] * v.z};
  }
};

// The increment's constants and the law's in every lane, made once per sweep into locals: stores
// through the output arrays could alias an Input, never these.
template <class P>
struct Constants {
  M3<P> H, cell_increment, dH_Hinv_dt;
  typename P::D dt, half_dt, zero, half;
  HertzMindlinLaw<P> law;
  static Constants of(const Input& in) {
    return {M3<P>::of(in.H),     M3<P>::of(in.cell_increment), M3<P>::of(in.dH_Hinv_dt),
            P::set1(in.dt),      P::set1(0.5 * in.dt),         P::set1(0.0),
            P::set1(0.5),        HertzMindlinLaw<P>::of(in.law)};
  }
};

// Running maxima over the lanes: the largest stiffnesses (a max is exact in any order).
template <class P>
struct Maxima {
  typename P::D kn_max, kt_max;
  std::int64_t skipped = 0;  // idle packs skipped (not a maximum: a count)
};

// The Love–Weber virial of a range of pairs in eight interleaved partial sums ("virtual lanes"):
// pair begin + 8 q + l of the range's whole octets goes to lane l, and the pairs after the last
// whole octet to a serial sum. The lanes of a W-wide pack are virtual lanes (8 / W slots, pack m
// of the range in slot m % (8 / W)), so every kernel, whatever its width, forms the same partial
// sums and the same total; contact_stress() (forces.cpp) sums the same way. Eight independent
// chains instead of one: the additions no longer wait on each other.
template <class P>
struct Virial {
  static constexpr int slots = 8 / P::W;
  typename P::D lane[slots][9];
  double tail[9];
  static Virial zero() {
    Virial v;
    for (int s = 0; s < slots; ++s)
      for (int e = 0; e < 9; ++e) v.lane[s][e] = P::set1(0.0);
    for (int e = 0; e < 9; ++e) v.tail[e] = 0.0;
    return v;
  }
  // Lanes 0..7 added in order, then the tail.
  void total(double (&out)[9]) const {
    for (int e = 0; e < 9; ++e) {
      double sum = 0.0;
      for (int s = 0; s < slots; ++s) {
        double x[P::W];
        P::to_array(lane[s][e], x);
        for (int l = 0; l < P::W; ++l) sum = sum + x[l];
      }
      out[e] = sum + tail[e];
    }
  }
};

// The geometry of pairs k .. k + W - 1: branch, distance, normal, overlap, Hertz force and
// stiffness, from the particles' records (columns s and R).
template <class P>
struct Geometry {
  using D = typename P::D;
  D gi[4], gj[4];
  V3<P> ds, l, n;
  D r, overlap, R_eff, a, f_N, K_N;
  typename P::M touching;
};

// The separation alone: enough to tell which pairs touch.
template <class P>
inline void separation(const Input& in, const Constants<P>& c, std::int64_t k, Geometry<P>& g) {
  // Both particles' records (pair_sweep.hpp) by row loads and transposes.
  P::columns(in.grain, in.grain_stride, in.first + k, g.gi);
  P::columns(in.grain, in.grain_stride, in.second + k, g.gj);
  V3<P> shift;
  P::shift3(in.shift, k, shift.x, shift.y, shift.z);
  g.ds = (V3<P>{g.gj[0], g.gj[1], g.gj[2]} + shift) - V3<P>{g.gi[0], g.gi[1], g.gi[2]};
  g.l = c.H * g.ds;
  g.r = contact_distance<P>(g.l);
  g.overlap = contact_overlap<P>(g.gi[3], g.gj[3], g.r);
  g.touching = P::gt(g.overlap, c.zero);
}

// The rest: normal, Hertz force and stiffness (NaN where not touching: discarded by the callers).
template <class P>
inline void contact(const Constants<P>& c, Geometry<P>& g) {
  g.n = contact_normal<P>(g.l, g.r);
  g.R_eff = effective_radius<P>(g.gi[3], g.gj[3]);
  g.a = contact_radius<P>(g.overlap, g.R_eff);
  g.f_N = c.law.normal_force(g.a, g.overlap);
  g.K_N = c.law.normal_stiffness(g.a);
}

template <class P>
inline Geometry<P> geometry(const Input& in, const Constants<P>& c, std::int64_t k) {
  Geometry<P> g;
  separation(in, c, k, g);
  contact(c, g);
  return g;
}

// state.pair_forces of pairs k .. (zeros where not touching), given their F.
template <class P>
inline void store_pair_forces(const Input& in, const Constants<P>& c, std::int64_t k, const Geometry<P>& g,
                              const V3<P>& F) {
  const V3<P> none{c.zero, c.zero, c.zero};
  store3(in.force + 3 * k, select<P>(g.touching, F, none));
  store3(in.normal + 3 * k, select<P>(g.touching, g.n, none));
  P::store(in.normal_force + k, P::select(g.touching, g.f_N, c.zero));
  P::store(in.overlap + k, g.overlap);
  P::store(in.distance + k, g.r);
}

// The idle-pack entry of the pack of W pairs from pair k (Input::idle).
template <class P>
inline IdlePack& idle_entry(const Input& in, std::int64_t k) {
  return in.idle[static_cast<std::uint64_t>(k) / P::W];
}

// Of pairs k .. k + count - 1 (count <= 8), those touching (bit l of `touching`) and in the
// gather's skin (byte l of `skin`): the groups of both their particles flagged (Input::skin).
// Threads may flag the same group at once: relaxed atomic stores of the same 1.
inline void mark_skin_touching(const Input& in, std::int64_t k, int count, unsigned touching, std::uint64_t skin) {
  for (int l = 0; l < count; ++l)
    if (((touching >> l) & 1u) && ((skin >> (8 * l)) & 0xffu)) {
      __atomic_store_n(in.skin_active + in.first[k + l] / 4, std::uint8_t{1}, __ATOMIC_RELAXED);
      __atomic_store_n(in.skin_active + in.second[k + l] / 4, std::uint8_t{1}, __ATOMIC_RELAXED);
    }
}

// Pairs k .. k + W - 1: the contact law, the pairs' slots of the output arrays, and their terms
// of the sums (virial slot `slot`, or with Tail the virial's serial tail).
template <class P, bool Friction, bool CellMoves, bool Tail, class V>
inline void pairs_at(const Input& in, const Constants<P>& c, std::int64_t k, Maxima<P>& sums, V& virial,
                     int slot) {
  using D = typename P::D;
  using M = typename P::M;
  if constexpr (Friction && !Tail) {
    // An idle pack whose smallest gap the motion since its last evaluation cannot have closed
    // (in.gap_budget: the engine's bound on any gap's change): still idle, its record still the
    // zeros it stored, its virial terms zeros (adding +0 leaves a sum that is never -0 as it is).
    if (in.idle) {
      const IdlePack& idle = idle_entry<P>(in, k);
      if (in.gap_budget - idle.stamp < idle.gap) {
        ++sums.skipped;
        return;
      }
    }
  }
  Geometry<P> g;
  separation(in, c, k, g);
  const M touching = g.touching;
  const V3<P> none{c.zero, c.zero, c.zero};
  if constexpr (Friction && !Tail) {
    // A pack of pairs none of which touches now or touched at the last evaluation (build_pairs
    // lists, per block of particles, the pairs touching at the build first, so the listed pairs
    // in the skin come in whole packs): their history is zero and stays so (a pair without a
    // stored normal has no stored force and no sliding flag), their F and n x F are zeros.
    // What the law would store, without the law, and without the normal, the divisions and the
    // transposes. The record's delta / 2 is left zero too: the gather multiplies it into zero
    // torques only, so any finite value gives its sums bitwise.
    if (!P::any(touching) && !P::any_set(in.history_normal + 3 * k)) {
      P::store_zero_records(in.gather_record + 8 * k);
      if (in.idle) {
        double gap[P::W];
        P::to_array(c.zero - g.overlap, gap);
        double smallest = gap[0];
        for (int l = 1; l < P::W; ++l) smallest = gap[l] < smallest ? gap[l] : smallest;
        idle_entry<P>(in, k) = {smallest, in.gap_budget};
      }
      if (in.force) {
        g.n = none;
        g.f_N = c.zero;
        store_pair_forces(in, c, k, g, none);
      }
      for (int e = 0; e < 9; ++e) virial.lane[slot][e] = virial.lane[slot][e] + c.zero;
      return;
    }
  }
  contact(c, g);
  const V3<P>& n = g.n;
  V3<P> F = scaled(g.f_N, n);
  if constexpr (Friction && !Tail) {
    if (in.idle) {  // not idle: evaluated next time (stored only when it changes: no dirty line)
      double& gap = idle_entry<P>(in, k).gap;
      if (gap != -1.0) gap = -1.0;
    }
  }
  if constexpr (Friction) {
    const V3<P> n_old = load3<P>(in.history_normal + 3 * k);
    const D K_T = c.law.tangential_stiffness(g.a);
    D vi[4], vj[4];
    P::columns(in.grain + 4, in.grain_stride, in.first + k, vi);
    P::columns(in.grain + 4, in.grain_stride, in.second + k, vj);
    const V3<P> v_i{vi[0], vi[1], vi[2]}, v_j{vj[0], vj[1], vj[2]};
    const V3<P> v_rel = v_j - v_i;
    V3<P> dl;  // the branch's change: the cell's deformation of the old branch, and the motion
    if constexpr (CellMoves) dl = (c.cell_increment * g.ds - c.dH_Hinv_dt * v_rel) + scaled(c.dt, v_rel);
    else dl = scaled(c.dt, v_rel);
    D wi[4], wj[4];
    P::columns(in.grain + 8, in.grain_stride, in.first + k, wi);
    P::columns(in.grain + 8, in.grain_stride, in.second + k, wj);
    const V3<P> w_i{wi[0], wi[1], wi[2]}, w_j{wj[0], wj[1], wj[2]};
    const V3<P> slip = contact_slip<P>(dl, n, lever_arm<P>(g.gi[3], g.overlap), w_i,
                                       lever_arm<P>(g.gj[3], g.overlap), w_j, c.dt);
    const D twist = contact_twist<P>(w_i, w_j, n, c.half_dt);
    const V3<P> ft_old = load3<P>(in.tangential_force + 3 * k);
    M sliding;
    const V3<P> ft = c.law.tangential_update(ft_old, n_old, n, twist, g.f_N, K_T, slip, touching, sliding);
    F = F + ft;
    store3(in.tangential_force + 3 * k, select<P>(touching, ft, none));
    store3(in.history_normal + 3 * k, select<P>(touching, n, none));
    P::store_flags(in.sliding + k, sliding);
    sums.kt_max = P::max(sums.kt_max, P::select(touching, K_T, c.zero));
    // What the gather reads of the pair, in one 64-byte record: F, n x F, delta / 2 (pair_sweep.hpp;
    // 0.5 delta as lever_arm forms it: the gather's arm R - delta / 2 is then bitwise the slip's).
    const V3<P> m = select<P>(touching, cross(n, F), none);
    const V3<P> Fk = select<P>(touching, F, none);
    const D record[8] = {Fk.x, Fk.y, Fk.z, m.x, m.y, m.z, c.half * g.overlap, c.zero};
    P::store_records(in.gather_record + 8 * k, record);
    if (in.skin) {  // a skin pair touching: its particles' groups go back to the full schedule
      std::uint64_t skin = 0;
      __builtin_memcpy(&skin, in.skin + k, P::W);
      if (skin != 0) [[unlikely]] mark_skin_touching(in, k, P::W, P::bits(touching), skin);
    }
  }
  // With friction, state.pair_forces may be left to fill_pair_forces (null outputs): the gather
  // reads the record.
  if (!Friction || in.force) store_pair_forces(in, c, k, g, F);
  sums.kn_max = P::max(sums.kn_max, P::select(touching, g.K_N, c.zero));
  // Love–Weber: the terms (|l| F_a) n_b, zero for a pair not touching.
  F = select<P>(touching, F, none);
  const V3<P> n_kept = select<P>(touching, n, none);
  const D rF[3] = {g.r * F.x, g.r * F.y, g.r * F.z};
  const D nb[3] = {n_kept.x, n_kept.y, n_kept.z};
  if constexpr (!Tail) {
    for (int e = 0; e < 9; ++e) virial.lane[slot][e] = virial.lane[slot][e] + rF[e / 3] * nb[e % 3];
  } else {
    for (int e = 0; e < 9; ++e) {
      double x[P::W];
      P::to_array(rF[e / 3] * nb[e % 3], x);
      for (int l = 0; l < P::W; ++l) virial.tail[e] = virial.tail[e] + x[l];
    }
  }
}

// What pairs k .. k + count - 1 will touch, asked for `prefetch_distance` pairs ahead of their
// turn: the second particle's record (its index jumps, so no hardware prefetcher foresees it,
// and in a block next to the other thread's particles another core wrote it in the drift), and,
// for writing, the pair's gather record (which the other thread's gather may have read, and a
// store to it would wait for the line). A prefetch changes no value. Measured at 10,000 spheres:
// 3-7 % off the step with two threads, none lost with one.
constexpr std::int64_t prefetch_distance = 48;
template <bool Friction>
inline void prefetch_pairs(const Input& in, std::int64_t k, int count) {
  for (int l = 0; l < count; ++l) {
    const double* gj = in.grain + static_cast<std::int64_t>(in.grain_stride) * in.second[k + l];
    __builtin_prefetch(gj);
    if constexpr (Friction) {
      __builtin_prefetch(gj + 8);
      __builtin_prefetch(in.gather_record + 8 * (k + l), 1);
    }
  }
}

// The sweep of pairs [begin, end): the whole octets on pack P (8 / W packs each), the pairs after
// them on ScalarPack, in the virial's serial tail.
template <class P, bool Friction, bool CellMoves>
void sweep_range(const Input& input, std::int64_t begin, std::int64_t end, ChunkResult& out) {
  constexpr int W = P::W;
  const Input in = input;  // a local copy: the byte stores of the sliding flags cannot alias it
  const Constants<P> c = Constants<P>::of(in);
  Maxima<P> maxima{P::set1(0.0), P::set1(0.0)};
  Virial<P> virial = Virial<P>::zero();
  const std::int64_t octets_end = begin + (end - begin) / 8 * 8;
  std::int64_t k = begin;
  for (int slot = 0; k < octets_end; k += W, slot = (slot + 1) % Virial<P>::slots) {
    if (k + prefetch_distance + W <= end) prefetch_pairs<Friction>(in, k + prefetch_distance, W);
    pairs_at<P, Friction, CellMoves, false>(in, c, k, maxima, virial, slot);
  }
  double kn[W], kt[W];
  P::to_array(maxima.kn_max, kn);
  P::to_array(maxima.kt_max, kt);
  Maxima<ScalarPack> tail{0.0, 0.0};
  for (int l = 0; l < W; ++l) {
    tail.kn_max = kn[l] > tail.kn_max ? kn[l] : tail.kn_max;
    tail.kt_max = kt[l] > tail.kt_max ? kt[l] : tail.kt_max;
  }
  const Constants<ScalarPack> c1 = Constants<ScalarPack>::of(in);
  for (; k < end; ++k) pairs_at<ScalarPack, Friction, CellMoves, true>(in, c1, k, tail, virial, -1);
  virial.total(out.virial);
  out.max_normal_stiffness = tail.kn_max;
  out.max_tangential_stiffness = tail.kt_max;
  out.skipped_packs = maxima.skipped;
}

// The four specialisations (a frictionless scene never touches history or spins; a cell held
// still skips the slip's two affine products).
template <class P>
void sweep(const Input& in, std::int64_t begin, std::int64_t end, bool friction, bool cell_moves,
           ChunkResult& out) {
  if (!friction) sweep_range<P, false, false>(in, begin, end, out);
  else if (cell_moves) sweep_range<P, true, true>(in, begin, end, out);
  else sweep_range<P, true, false>(in, begin, end, out);
}

// state.pair_forces of pairs [begin, end) from the positions and the tangential history the last
// sweep left (fill_pair_forces, forces.cpp): F = f_N n + f_T, the very operations of pairs_at,
// so bitwise what the sweep would have stored.
template <class P>
inline void pair_forces_at(const Input& in, const Constants<P>& c, std::int64_t k, bool friction) {
  const Geometry<P> g = geometry<P>(in, c, k);
  V3<P> F = scaled(g.f_N, g.n);
  if (friction) F = F + load3<P>(in.tangential_force + 3 * k);
  store_pair_forces(in, c, k, g, F);
}

template <class P>
void pair_forces(const Input& input, std::int64_t begin, std::int64_t end, bool friction) {
  const Input in = input;
  const Constants<P> c = Constants<P>::of(in);
  const Constants<ScalarPack> c1 = Constants<ScalarPack>::of(in);
  std::int64_t k = begin;
  for (; k + P::W <= end; k += P::W) pair_forces_at(in, c, k, friction);
  for (; k < end; ++k) pair_forces_at(in, c1, k, friction);
}

}  // namespace dem::sweep

// The entry points of pair_sweep.hpp for one instruction set, in its pair_sweep_<isa>.cpp: the
// templates above on that file's pack.
#define GRANSTIFF_DEFINE_PAIR_KERNELS(isa, Pack)                                                    \
  namespace dem::sweep {                                                                            \
  void sweep_##isa(const Input& in, std::int64_t begin, std::int64_t end, bool friction,            \
                   bool cell_moves, ChunkResult& out) {                                             \
    sweep<Pack>(in, begin, end, friction, cell_moves, out);                                         \
  }                                                                                                 \
  void pair_forces_##isa(const Input& in, std::int64_t begin, std::int64_t end, bool friction) {    \
    pair_forces<Pack>(in, begin, end, friction);                                                    \
  }                                                                                                 \
  }
