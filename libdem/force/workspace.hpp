#pragma once
// What a ForceWorkspace holds (forces.hpp), for the force routine's own code in libdem/force/:
// everyone else steers a workspace through its member functions.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "libdem/force/forces.hpp"
#include "libdem/force/pair_sweep.hpp"

namespace dem {

struct ForceWorkspace::Contents {
  // Per pair (friction only), what the gather reads: F, n x F (exact zeros when the pair is not
  // touching), delta / 2 (any finite value then: it only multiplies the zero n x F), in one
  // cache line. The pair sweep writes it once (with the half it forms for its own lever arms);
  // the gather turns it into both particles' forces and torques (-arm n x F), so the cross
  // product is not done twice, the normal is not read again, and each of the gather's random
  // reads is one line.
  struct alignas(64) PairRecord {
    double v[8];
  };
  std::vector<PairRecord> record;
  // Per particle, what the pair sweep reads of it, in 64-byte lines (sweep::Input::grain): two
  // lines with friction (s, R, v, w), half a line without (s, R).
  std::vector<PairRecord> grain;
  // True when `grain` already holds the particles as they are (the engine's drift writes it as it
  // moves them, grain_records): the next evaluation uses it as it is, once.
  bool grain_current = false;
  // Idle packs skipped (sweep::Input::idle), for a caller that bounds the motion between
  // evaluations: gap_budget grows by at least the largest change of any listed pair's surface
  // gap since the last evaluation; clearing idle forgets every pack (after a list build, or
  // when the state was changed from outside). skip_idle false: every pack evaluated. Skipping
  // changes no result, only the work. The entries are per pack of the kernel that made them
  // (idle_width pairs): another kernel starts afresh.
  bool skip_idle = false;
  double gap_budget = 0;
  std::vector<sweep::IdlePack> idle;
  int idle_width = 0;
  // With time_phases, the wall time of the pair sweep and of the gather (with any half-kick in
  // it) is added here at each evaluation (a benchmark's breakdown; two clock reads each).
  bool time_phases = false;
  double sweep_seconds = 0, gather_seconds = 0;
  // The gather's schedule (sweep::GatherInput::schedule), derived from the pair list's adjacency
  // and kept while it stands: made again when the list's size, the adjacency's size or its data
  // address differ from schedule_of (a rebuilt or copied list), or when cleared.
  std::vector<std::int32_t> schedule_offset, schedule;
  // With it, the core schedule, the skin pairs and the groups' flags (sweep::Input::skin).
  std::vector<std::int32_t> core_schedule_offset, core_schedule;
  std::vector<std::uint8_t> skin, skin_active;
  struct ListKey {
    const void* adjacency = nullptr;
    std::size_t pairs = 0, entries = 0, particles = 0;
    bool operator==(const ListKey&) const = default;
  } schedule_of;
  // The sweep's chunk bounds for the list (one chunk per block of particles) and the threads'
  // runs of blocks (thread_blocks), kept while the list stands as the schedule is: the drift,
  // the sweep and the gather of a step all use them.
  struct Partition {
    ListKey of;
    int threads = 0;  // 0: not made
    std::vector<std::int64_t> bounds, runs;
  } partition;
};

}  // namespace dem
