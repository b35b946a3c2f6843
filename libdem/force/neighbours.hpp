#pragma once
// Verlet pair list built with cell lists in reduced coordinates, valid for any (sheared,
// stretched) periodic cell whose face widths hold at least three bins.
#include <array>
#include <cstdint>
#include <vector>

#include "libdem/core/cell.hpp"
#include "libdem/core/particles.hpp"

namespace dem {

struct PairList {
  std::vector<std::int32_t> first, second;  // i < j is not assumed; each unordered pair once
  std::vector<Int3> shift;                  // branch l = H (s_j + shift - s_i)
  // What the list was built against, for the rebuild criterion.
  std::vector<Vec3> position_at_build;
  Mat3 cell_at_build = Mat3::Identity();
  double skin = 0;
  double max_radius = 0;
  // Per-particle adjacency in a fixed order, so every force gather sums in the same order
  // whatever the thread count: pair index * 2 + (1 if the particle is `second`).
  std::vector<std::int32_t> adjacency_offset, adjacency;

  std::size_t size() const { return first.size(); }
};

// The pair list's blocks: build_pairs lists the pairs by blocks of pair_block particles (of
// `first`), and within a block those touching at the build before those only within the skin.
// The force routine sweeps the list in these blocks (one chunk each, so the threads' chunks are
// alike in cost and touch their own particles), and runs its contact law on packs of consecutive
// pairs: a pack of pairs in the skin costs it almost nothing (pair_kernel.hpp).
inline constexpr std::int32_t pair_block = 256;

// Wraps positions into [0,1) (updating images), then builds the list of all pairs whose surface
// gap is below `skin`, in pair_block blocks as above. Throws if the cell is too thin for the
// cut-off.
PairList build_pairs(Particles& particles, const Cell& cell, double skin);

// The per-particle adjacency (adjacency_offset, adjacency) of the list's pairs, derived from
// `first` and `second` alone: a restart re-derives it rather than trusting a stored one.
void build_adjacency(PairList& list, std::size_t n_particles);

// True when some pair not in the list could have come into contact: twice the largest
// fluctuation displacement since the build plus the stretch of any branch by the cell's
// deformation since the build exceed the skin (docs/design.md "The Verlet list").
bool needs_rebuild(const PairList& pairs, const Particles& particles, const Cell& cell);
// The same criterion given the largest squared Cartesian displacement H (s - s_build) since the
// build, for a caller that measures it while it moves the particles anyway.
bool needs_rebuild(const PairList& pairs, double max_displacement2, const Cell& cell);

// Every pair in contact range by brute force over all images within one cell of the minimum:
// the reference the cell-list build is tested against.
std::vector<std::array<std::int64_t, 5>> brute_force_pairs(const Particles& particles,
                                                           const Cell& cell, double skin);

}  // namespace dem
