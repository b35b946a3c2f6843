#include "libdem/force/forces.hpp"

#include <omp.h>

#include "libdem/force/pair_sweep.hpp"
#include "libdem/force/workspace.hpp"
#include "libdem/parallel/reduce.hpp"
#include "libdem/parallel/team.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace dem {

ForceWorkspace::ForceWorkspace() : contents_(std::make_unique<Contents>()) {}
ForceWorkspace::~ForceWorkspace() = default;
ForceWorkspace::ForceWorkspace(const ForceWorkspace& o) : contents_(std::make_unique<Contents>(*o.contents_)) {}
ForceWorkspace& ForceWorkspace::operator=(const ForceWorkspace& o) {
  *contents_ = *o.contents_;
  return *this;
}
// A moved-from workspace stays usable (its contents emptied, not gone).
ForceWorkspace::ForceWorkspace(ForceWorkspace&& o) : contents_(std::make_unique<Contents>(std::move(*o.contents_))) {}
ForceWorkspace& ForceWorkspace::operator=(ForceWorkspace&& o) {
  *contents_ = std::move(*o.contents_);
  return *this;
}

void ForceWorkspace::grain_written() { contents_->grain_current = true; }
void ForceWorkspace::grain_outdated() { contents_->grain_current = false; }
void ForceWorkspace::forget_pairs() {
  contents_->idle.clear();
  contents_->schedule_offset.clear();
  contents_->partition.threads = 0;
}
void ForceWorkspace::skip_idle_packs(bool on) {
  contents_->skip_idle = on;
  if (!on) contents_->idle.clear();  // the motion from here is not in the budget
}
void ForceWorkspace::widen_gap_budget(double gap_change) { contents_->gap_budget += gap_change; }
void ForceWorkspace::time_phases(bool on) { contents_->time_phases = on; }
double ForceWorkspace::sweep_seconds() const { return contents_->sweep_seconds; }
double ForceWorkspace::gather_seconds() const { return contents_->gather_seconds; }

namespace {

using Workspace = ForceWorkspace::Contents;
using PairRecord = Workspace::PairRecord;

double* grain_records(Workspace& workspace, std::size_t n, bool friction) {
  workspace.grain.resize((n * static_cast<std::size_t>(grain_stride(friction)) + 7) / 8);
  return workspace.grain.empty() ? nullptr : workspace.grain.data()->v;
}

const std::vector<std::int64_t>& thread_blocks(const State& state, Workspace& workspace, int threads);
void resize_pair_forces(PairForces& pf, std::size_t n) {
  pf.deferred = false;
  pf.force.resize(n);
  pf.normal.resize(n);
  pf.normal_force.resize(n);
  pf.overlap.resize(n);
  pf.distance.resize(n);
}

// Empty, keeping the memory for the next fill.
void clear_pair_forces(PairForces& pf) {
  pf.deferred = true;
  pf.force.clear();
  pf.normal.clear();
  pf.normal_force.clear();
  pf.overlap.clear();
  pf.distance.clear();
}

// The kernel the pair sweep runs on: the widest instruction set this CPU has, unless a test or
// a benchmark asked for another (select_force_kernel, or GRANSTIFF_FORCE_KERNEL=scalar|avx2|avx512
// in the environment). Every kernel gives bitwise the same result (pair_sweep.hpp).
ForceKernel widest_supported() {
  if (force_kernel_supported(ForceKernel::avx512)) return ForceKernel::avx512;
  if (force_kernel_supported(ForceKernel::avx2)) return ForceKernel::avx2;
  return ForceKernel::scalar;
}

ForceKernel from_environment() {
  const char* e = std::getenv("GRANSTIFF_FORCE_KERNEL");
  if (!e) return widest_supported();
  for (ForceKernel k : {ForceKernel::scalar, ForceKernel::avx2, ForceKernel::avx512})
    if (std::strcmp(e, force_kernel_name(k)) == 0) {
      if (!force_kernel_supported(k))
        throw std::runtime_error(std::string("GRANSTIFF_FORCE_KERNEL=") + e + ": this CPU lacks it");
      return k;
    }
  throw std::runtime_error(std::string("GRANSTIFF_FORCE_KERNEL=") + e + ": expected scalar, avx2 or avx512");
}

std::atomic<ForceKernel>& current_kernel() {
  static std::atomic<ForceKernel> k{from_environment()};
  return k;
}

sweep::Kernel kernel_function(ForceKernel k) {
  switch (k) {
    case ForceKernel::avx512: return sweep::sweep_avx512;
    case ForceKernel::avx2: return sweep::sweep_avx2;
    default: return sweep::sweep_scalar;
  }
}

// The pairs a kernel evaluates at once (its pack, pair_kernel.hpp).
int kernel_width(ForceKernel k) {
  switch (k) {
    case ForceKernel::avx512: return 8;
    case ForceKernel::avx2: return 4;
    default: return 1;
  }
}

void row_major(const Mat3& m, double* out) {
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) out[3 * a + b] = m(a, b);
}

// The sweep's per-particle records (sweep::Input::grain): copies of the particle arrays, so
// every value the kernels read is the same double.
int fill_grain_records(const Particles& p, bool friction, Workspace& workspace) {
  const int stride = grain_stride(friction);
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  double* g = grain_records(workspace, p.size(), friction);
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
  for (std::int64_t a = 0; a < n; ++a) {
    double* r = g + stride * a;
    for (int c = 0; c < 3; ++c) r[c] = p.position[a][c];
    r[3] = p.radius[a];
    if (friction) {
      for (int c = 0; c < 3; ++c) {
        r[4 + c] = p.velocity[a][c];
        r[8 + c] = p.angular_velocity[a][c];
      }
      r[7] = 0.0;
      for (int c = 11; c < 16; ++c) r[c] = 0.0;
    }
  }
  return stride;
}

Workspace::ListKey list_key(const State& state) {
  const PairList& list = state.pairs;
  return {list.adjacency.data(), list.size(), list.adjacency.size(), state.particles.size()};
}

// Whether the workspace holds the gather's schedule for the list in `state`.
bool schedule_made(const State& state, const Workspace& w) {
  return w.schedule_of == list_key(state) && !w.schedule_offset.empty();
}

sweep::Input sweep_input(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                         State& s, Workspace& workspace, bool friction) {
  std::vector<PairRecord>& records = workspace.record;
  Particles& p = s.particles;
  PairForces& f = s.pair_forces;
  ContactHistory& h = s.history;
  auto raw = [](auto& v) { return v.empty() ? nullptr : v.data()->data(); };
  sweep::Input in{};
  in.first = s.pairs.first.data();
  in.second = s.pairs.second.data();
  in.shift = raw(s.pairs.shift);
  in.grain_stride = workspace.grain_current ? grain_stride(friction) : fill_grain_records(p, friction, workspace);
  workspace.grain_current = false;
  in.grain = workspace.grain.empty() ? nullptr : workspace.grain.data()->v;
  in.force = raw(f.force);
  in.normal = raw(f.normal);
  in.normal_force = f.normal_force.data();
  in.overlap = f.overlap.data();
  in.distance = f.distance.data();
  in.tangential_force = raw(h.tangential_force);
  in.history_normal = raw(h.normal);
  in.sliding = h.sliding.data();
  in.gather_record = records.empty() ? nullptr : records.data()->v;
  if (friction && schedule_made(s, workspace)) {  // the gather's skin pairs (Input::skin)
    in.skin = workspace.skin.data();
    in.skin_active = workspace.skin_active.data();
  }
  row_major(s.cell.H, in.H);
  row_major(cell_increment, in.cell_increment);
  row_major(cell_increment * s.cell.H.inverse() * dt, in.dH_Hinv_dt);
  in.dt = dt;
  in.law = law.factors();
  return in;
}

// The pair ranges the sweep's chunks take: chunk c, the pairs of block c of the list (those
// whose `first` is in [c, c + 1) * pair_block, neighbours.hpp), found by bisection. A list not so
// grouped still gets a partition of its pairs into ranges (each bound at least the one before),
// only not by block. Independent of the thread count, and so is the virial's sum.
std::vector<std::int64_t> chunk_bounds(const State& state) {
  const std::vector<std::int32_t>& first = state.pairs.first;
  const std::int64_t n = static_cast<std::int64_t>(state.particles.size());
  const std::int64_t n_chunks = std::max<std::int64_t>(1, (n + pair_block - 1) / pair_block);
  std::vector<std::int64_t> bounds(static_cast<std::size_t>(n_chunks) + 1, static_cast<std::int64_t>(first.size()));
  bounds[0] = 0;
  for (std::int64_t c = 1; c < n_chunks; ++c) {
    // Bisection for the first pair of block c (defined for any list: some index in range).
    std::int64_t lo = bounds[static_cast<std::size_t>(c) - 1], hi = static_cast<std::int64_t>(first.size());
    while (lo < hi) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      if (first[static_cast<std::size_t>(mid)] / pair_block < c) lo = mid + 1;
      else hi = mid;
    }
    bounds[static_cast<std::size_t>(c)] = lo;
  }
  return bounds;
}

// Thread t's run of chunks (of blocks: chunk c holds block c's pairs) starts at run[t]: the
// first chunk at or after pair pairs * t / threads, so that each run has about equal pairs.
std::vector<std::int64_t> runs_of_equal_pairs(const std::vector<std::int64_t>& bounds, int threads) {
  const std::int64_t n_chunks = static_cast<std::int64_t>(bounds.size()) - 1, pairs = bounds.back();
  std::vector<std::int64_t> run(static_cast<std::size_t>(threads) + 1, n_chunks);
  for (int t = 0; t < threads; ++t)
    run[static_cast<std::size_t>(t)] = std::lower_bound(bounds.begin(), bounds.end() - 1, pairs * t / threads) - bounds.begin();
  return run;
}

// The Love–Weber virial summed exactly as the sweep sums it (pair_kernel.hpp, Virial): per
// chunk, eight interleaved partial sums over the range's whole octets, added in lane order, then
// the remaining pairs one after the other; the chunks in order. contact_stress() uses it, so a
// restarted engine sees bitwise the stress the uninterrupted one saw.
Mat3 virial_in_kernel_order(const State& state) {
  const PairForces& pf = state.pair_forces;
  const std::vector<std::int64_t> bounds = chunk_bounds(state);
  Mat3 virial = Mat3::Zero();
  for (std::size_t c = 0; c + 1 < bounds.size(); ++c) {
    const std::int64_t begin = bounds[c], end = bounds[c + 1];
    const std::int64_t octets_end = begin + (end - begin) / 8 * 8;
    double lane[8][9] = {}, tail[9] = {};
    for (std::int64_t k = begin; k < end; ++k) {
      double* sum = k < octets_end ? lane[(k - begin) % 8] : tail;
      const std::size_t q = static_cast<std::size_t>(k);
      for (int e = 0; e < 9; ++e)
        sum[e] = sum[e] + (pf.distance[q] * pf.force[q][e / 3]) * pf.normal[q][e % 3];
    }
    Mat3 part;
    for (int e = 0; e < 9; ++e) {
      double total = 0.0;
      for (int l = 0; l < 8; ++l) total = total + lane[l][e];
      part(e / 3, e % 3) = total + tail[e];
    }
    virial += part;
  }
  return virial;
}

// Pass 1, over pairs in order, in chunks (chunk_bounds); the kernels sum each chunk's virial as
// virial_in_kernel_order() does, so the stress is bitwise the same for any thread count and any
// kernel.
ForceSummary pair_pass(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                       State& state, Workspace& workspace, bool friction, bool defer_pair_forces) {
  sweep::Input in = sweep_input(law, cell_increment, dt, state, workspace, friction);
  if (defer_pair_forces) in.force = in.normal = in.normal_force = in.overlap = in.distance = nullptr;
  // Idle packs may be skipped only when their pair forces are not written (deferred) and their
  // records stay as the last evaluation stored them (the same list, the same record array).
  const ForceKernel which = current_kernel().load(std::memory_order_relaxed);
  if (friction && defer_pair_forces && workspace.skip_idle) {
    // An entry per pair (enough for any width; a pack uses the one at k / W): a kernel of
    // another width starts afresh.
    const int width = kernel_width(which);
    if (workspace.idle.size() != state.pairs.size() || workspace.idle_width != width) {
      workspace.idle.assign(state.pairs.size(), sweep::IdlePack{-1.0, 0.0});
      workspace.idle_width = width;
    }
    in.idle = workspace.idle.data();
    in.gap_budget = workspace.gap_budget;
  }
  const sweep::Kernel kernel = kernel_function(which);
  // Without friction the cell's motion does not enter (no tangential slip).
  const bool cell_moves = friction && cell_increment != Mat3::Zero();
  const std::int64_t n = static_cast<std::int64_t>(state.particles.size());
  const int team = team_threads(n);
  SharedItems chunks(thread_blocks(state, workspace, team));  // chunk c: the pairs of block c
  const std::vector<std::int64_t>& bounds = workspace.partition.bounds;
  const std::int64_t n_chunks = static_cast<std::int64_t>(bounds.size()) - 1;
  std::vector<Mat3> partial(static_cast<std::size_t>(n_chunks), Mat3::Zero());
  struct Most {  // per thread, apart from the others' (a cache line each)
    alignas(64) double kn_max = 0, kt_max = 0;
    std::int64_t skipped = 0;
  };
  std::vector<Most> most(static_cast<std::size_t>(team));
  // Contiguous chunks per thread, as the particle loops share out the particles (each thread's
  // pairs are then mostly of its own particles), with about equal numbers of pairs: the half list
  // gives the early blocks more pairs than the late ones (their particles' neighbours have the
  // higher indices more often, the periodic images among them). A thread done with its run takes
  // what is left of the other's (SharedItems). Which thread sweeps a chunk changes no result:
  // each chunk's sums are its own.
  for_each_item(team, chunks, [&](std::int64_t c, int t) {
    sweep::ChunkResult r;
    kernel(in, bounds[static_cast<std::size_t>(c)], bounds[static_cast<std::size_t>(c) + 1], friction, cell_moves, r);
    for (int e = 0; e < 9; ++e) partial[static_cast<std::size_t>(c)](e / 3, e % 3) = r.virial[e];
    Most& m = most[static_cast<std::size_t>(t)];
    m.kn_max = std::max(m.kn_max, r.max_normal_stiffness);
    m.kt_max = std::max(m.kt_max, r.max_tangential_stiffness);
    m.skipped += r.skipped_packs;
  });
  double kn_max = 0, kt_max = 0;
  std::int64_t skipped = 0;
  for (const Most& m : most) {
    kn_max = std::max(kn_max, m.kn_max);
    kt_max = std::max(kt_max, m.kt_max);
    skipped += m.skipped;
  }
  Mat3 virial = Mat3::Zero();
  for (const Mat3& v : partial) virial += v;
  return {kn_max, kt_max, -0.5 * (virial + virial.transpose()) / state.cell.volume(), skipped};
}

// The entries of each group of four particles in lockstep order (sweep::GatherInput::schedule):
// of each particle, those `keep` accepts (an adjacency entry: pair * 2 + 1 if `second`), in
// adjacency order, as sweep::scheduled_entry, a particle's missing ones padded with the zero
// record (pair list.size()) as a `first`.
template <class Keep>
void lockstep(const PairList& list, std::size_t n, Keep keep, std::vector<std::int32_t>& offset,
              std::vector<std::int32_t>& schedule) {
  const std::int32_t padding = sweep::scheduled_entry(static_cast<std::int64_t>(list.size()), true);
  const std::size_t groups = n / 4;
  offset.assign(groups + 1, 0);
  schedule.clear();
  std::vector<std::int32_t> kept[4];
  for (std::size_t g = 0; g < groups; ++g) {
    std::size_t longest = 0;
    for (std::size_t q = 0; q < 4; ++q) {
      kept[q].clear();
      for (std::int32_t at = list.adjacency_offset[4 * g + q]; at < list.adjacency_offset[4 * g + q + 1]; ++at) {
        const std::int32_t entry = list.adjacency[static_cast<std::size_t>(at)];
        if (keep(entry)) kept[q].push_back(sweep::scheduled_entry(entry >> 1, (entry & 1) == 0));
      }
      longest = std::max(longest, kept[q].size());
    }
    for (std::size_t e = 0; e < longest; ++e)
      for (std::size_t q = 0; q < 4; ++q) schedule.push_back(e < kept[q].size() ? kept[q][e] : padding);
    offset[g + 1] = static_cast<std::int32_t>(schedule.size());
  }
}

// The gather's schedules (sweep::GatherInput::schedule, core_schedule) for the list in `state`,
// if not made yet, from the records the sweep just wrote: the pairs whose record is zeros now are
// the skin, and no group has seen one of them touch yet.
void ensure_schedule(const State& state, const std::vector<PairRecord>& records, Workspace& w) {
  if (schedule_made(state, w)) return;
  const PairList& list = state.pairs;
  const std::size_t n = state.particles.size();
  if (static_cast<std::int64_t>(list.size()) >= sweep::max_scheduled_pairs)
    throw std::length_error("evaluate_forces: " + std::to_string(list.size()) + " pairs, more than the gather's schedule holds (2^28)");
  lockstep(list, n, [](std::int32_t) { return true; }, w.schedule_offset, w.schedule);
  w.skin.assign(list.size(), 0);
  for (std::size_t k = 0; k < list.size(); ++k) {
    const double* r = records[k].v;  // F, n x F
    w.skin[k] = r[0] == 0.0 && r[1] == 0.0 && r[2] == 0.0 && r[3] == 0.0 && r[4] == 0.0 && r[5] == 0.0;
  }
  lockstep(list, n, [&](std::int32_t entry) { return !w.skin[static_cast<std::size_t>(entry >> 1)]; },
           w.core_schedule_offset, w.core_schedule);
  w.skin_active.assign(n / 4 + 1, 0);
  w.schedule_of = list_key(state);
}

// Pass 2, fixed-order gather: each particle sums its own pairs in adjacency order, so bitwise
// the same for any thread count. Pairs not touching contribute exact zeros (F and n x F are
// zero), which leave the sums bitwise unchanged: no branch on the overlap is needed.
template <bool Friction>
void gather(State& state, const std::vector<PairRecord>& records, const double* kick_factor,
            Workspace& workspace) {
  const std::int32_t* adjacency_offset = state.pairs.adjacency_offset.data();
  const std::int32_t* adjacency = state.pairs.adjacency.data();
  const Vec3* pair_force = state.pair_forces.force.data();
  const double* record = records.empty() ? nullptr : records.data()->v;
  const double* radius = state.particles.radius.data();
  Vec3* particle_force = state.particles.force.data();
  Vec3* particle_torque = state.particles.torque.data();
  const std::int64_t n = static_cast<std::int64_t>(state.particles.size());
  if (current_kernel().load(std::memory_order_relaxed) != ForceKernel::scalar) {
    // The same sums on AVX registers (pair_gather_avx2.cpp), in blocks of particles.
    if constexpr (Friction) ensure_schedule(state, records, workspace);
    auto raw = [](auto* v) { return reinterpret_cast<double*>(const_cast<Vec3*>(v)); };  // Vec3: 3 doubles
    const sweep::GatherInput g{adjacency_offset, adjacency,           raw(pair_force), record,
                               radius,           raw(particle_force), raw(particle_torque),
                               kick_factor,      raw(state.particles.velocity.data()),
                               raw(state.particles.angular_velocity.data()),
                               Friction ? workspace.schedule_offset.data() : nullptr,
                               Friction ? workspace.schedule.data() : nullptr,
                               Friction ? workspace.core_schedule_offset.data() : nullptr,
                               Friction ? workspace.core_schedule.data() : nullptr,
                               Friction ? workspace.skin_active.data() : nullptr};
    constexpr std::int64_t block = pair_block;  // the sweep's chunks: the same particles per thread
    const int threads = team_threads(n);
    SharedItems blocks(thread_blocks(state, workspace, threads));
    for_each_item(threads, blocks, [&](std::int64_t b, int) {
      sweep::gather_avx2(g, b * block, std::min(n, (b + 1) * block), Friction);
    });
    return;
  }
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
  for (std::int64_t i = 0; i < n; ++i) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (std::int32_t e = adjacency_offset[i]; e < adjacency_offset[i + 1]; ++e) {
      const std::int32_t k = adjacency[e] >> 1;
      // F acts on `second`, -F on `first` (f + (-F) is bitwise f - F).
      const double sign = (adjacency[e] & 1) ? 1.0 : -1.0;
      if constexpr (Friction) {
        const double* r = record + 8 * k;  // F, n x F, delta / 2 (ForceWorkspace)
        f += sign * Vec3(r[0], r[1], r[2]);
        // Torque about the centre: contact point at +arm n from `first`, -arm n from
        // `second`; both give -arm n x F.
        const double arm = radius[i] - r[6];
        t -= arm * Vec3(r[3], r[4], r[5]);
      } else {
        f += sign * pair_force[k];
      }
    }
    particle_force[i] = f;
    if constexpr (Friction) particle_torque[i] = t;
    if (kick_factor) {  // the second half-kick, as Engine::kick
      state.particles.velocity[i] += kick_factor[2 * i] * f;
      if constexpr (Friction) state.particles.angular_velocity[i] += kick_factor[2 * i + 1] * t;
    }
  }
}

// One kernel per scene kind, chosen once: a frictionless scene never touches history or spins.
template <bool Friction>
ForceSummary evaluate(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                      State& state, Workspace& workspace, bool defer_pair_forces, const double* kick_factor) {
  // Every slot is written by pass 1 before pass 2 reads it, but the last: a zero record, which
  // the gather's schedule pads with.
  if constexpr (Friction) {
    workspace.record.resize(state.pairs.size() + 1);
    workspace.record.back() = PairRecord{};
  }
  using Clock = std::chrono::steady_clock;
  const auto t0 = workspace.time_phases ? Clock::now() : Clock::time_point{};
  const ForceSummary s = pair_pass(law, cell_increment, dt, state, workspace, Friction, Friction && defer_pair_forces);
  const auto t1 = workspace.time_phases ? Clock::now() : Clock::time_point{};
  gather<Friction>(state, workspace.record, kick_factor, workspace);
  if (workspace.time_phases) {
    workspace.sweep_seconds += std::chrono::duration<double>(t1 - t0).count();
    workspace.gather_seconds += std::chrono::duration<double>(Clock::now() - t1).count();
  }
  return s;
}

const std::vector<std::int64_t>& thread_blocks(const State& state, Workspace& workspace, int threads) {
  Workspace::Partition& p = workspace.partition;
  const Workspace::ListKey key = list_key(state);
  if (p.threads != threads || !(p.of == key)) {
    if (!(p.of == key) || p.threads == 0) p.bounds = chunk_bounds(state);
    p.runs = runs_of_equal_pairs(p.bounds, threads);
    p.of = key;
    p.threads = threads;
  }
  return p.runs;
}

}  // namespace

const std::vector<std::int64_t>& thread_blocks(const State& state, ForceWorkspace& workspace, int threads) {
  return thread_blocks(state, workspace.contents(), threads);
}

double* grain_records(ForceWorkspace& workspace, std::size_t n, bool friction) {
  return grain_records(workspace.contents(), n, friction);
}

ForceSummary evaluate_forces(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                             State& state) {
  ForceWorkspace workspace;
  return evaluate_forces(law, cell_increment, dt, state, workspace);
}

ForceSummary evaluate_forces(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                             State& state, ForceWorkspace& workspace, PairForceOutput output,
                             const double* kick_factor) {
  const std::size_t n_pairs = state.pairs.size();
  const bool defer = output == PairForceOutput::deferred && law.friction > 0.0;
  if (defer) clear_pair_forces(state.pair_forces);  // none from here until fill_pair_forces
  else resize_pair_forces(state.pair_forces, n_pairs);
  Particles& p = state.particles;
  p.force.resize(p.size());
  const bool friction = law.friction > 0.0;
  if (friction) {
    if (!p.rotates()) p.angular_velocity.assign(p.size(), Vec3::Zero());
    p.torque.resize(p.size());
    if (state.history.tangential_force.size() != n_pairs) {
      state.history.tangential_force.assign(n_pairs, Vec3::Zero());
      state.history.normal.assign(n_pairs, Vec3::Zero());
      state.history.sliding.assign(n_pairs, 0);
    }
    return evaluate<true>(law, cell_increment, dt, state, workspace.contents(), defer, kick_factor);
  }
  if (kick_factor && p.rotates())
    throw std::logic_error("evaluate_forces: a half-kick of spins without friction (no torque is computed)");
  return evaluate<false>(law, cell_increment, dt, state, workspace.contents(), false, kick_factor);
}

void fill_pair_forces(const HertzMindlin& law, State& state, ForceWorkspace& workspace) {
  resize_pair_forces(state.pair_forces, state.pairs.size());
  const bool friction = law.friction > 0.0;
  const sweep::Input in = sweep_input(law, Mat3::Zero(), 0.0, state, workspace.contents(), friction);
  sweep::PairForcesKernel kernel = sweep::pair_forces_scalar;
  switch (current_kernel().load(std::memory_order_relaxed)) {
    case ForceKernel::avx512: kernel = sweep::pair_forces_avx512; break;
    case ForceKernel::avx2: kernel = sweep::pair_forces_avx2; break;
    default: break;
  }
  const std::int64_t n_pairs = static_cast<std::int64_t>(state.pairs.size());
  constexpr std::int64_t block = 4096;
#pragma omp parallel for schedule(static) if (n_pairs > 8 * parallel_threshold)
  for (std::int64_t b = 0; b < n_pairs; b += block) kernel(in, b, std::min(n_pairs, b + block), friction);
}

Mat3 contact_stress(const State& state) {
  // The order pair_pass() sums in, so a restarted engine sees bitwise the stress the
  // uninterrupted one saw.
  expect_pair_forces(state, "contact_stress");
  if (state.pair_forces.overlap.size() != state.pairs.size()) return Mat3::Zero();  // not evaluated yet
  const Mat3 virial = virial_in_kernel_order(state);
  return -0.5 * (virial + virial.transpose()) / state.cell.volume();
}

bool force_kernel_supported(ForceKernel k) {
  switch (k) {
    case ForceKernel::avx512: return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2");
    case ForceKernel::avx2: return __builtin_cpu_supports("avx2");
    default: return true;
  }
}

const char* force_kernel_name(ForceKernel k) {
  switch (k) {
    case ForceKernel::avx512: return "avx512";
    case ForceKernel::avx2: return "avx2";
    default: return "scalar";
  }
}

ForceKernel force_kernel() { return current_kernel().load(); }

void select_force_kernel(ForceKernel k) {
  if (!force_kernel_supported(k))
    throw std::runtime_error(std::string("force kernel ") + force_kernel_name(k) + ": this CPU lacks it");
  current_kernel().store(k);
}

State apply_increment(const State& state, const HertzMindlin& law, const std::vector<Vec3>& u,
                      const std::vector<Vec3>& theta, const Mat3& E) {
  State next = state;
  const Mat3 H_new = (Mat3::Identity() + E) * state.cell.H;
  const Mat3 H_new_inv = H_new.inverse();
  next.cell.H = H_new;
  Particles& p = next.particles;
  for (std::size_t a = 0; a < p.size(); ++a) {
    p.position[a] += H_new_inv * u[a];
    p.velocity[a] = u[a];  // motion over the increment with dt = 1
  }
  if (law.friction > 0.0) {
    p.angular_velocity.assign(p.size(), Vec3::Zero());
    for (std::size_t a = 0; a < p.size() && a < theta.size(); ++a) p.angular_velocity[a] = theta[a];
  }
  evaluate_forces(law, H_new - state.cell.H, 1.0, next);
  return next;
}

}  // namespace dem
