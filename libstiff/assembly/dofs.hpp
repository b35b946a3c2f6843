#pragma once
// Numbering of the unknowns: per active particle its translation (3) and, when the network has
// rotational stiffness, its rotation (3), particle-major so that K is banded like the network.
#include <cstdint>
#include <vector>

namespace stiff {

struct DofMap {
  std::vector<std::int32_t> translation;  // first unknown of particle p's translation, or -1
  std::vector<std::int32_t> rotation;     // first unknown of its rotation, or -1
  std::int32_t size = 0;
  std::int32_t pinned = -1;  // the particle whose translation is fixed (the 3 periodic modes)
  bool rotations = false;
};

// `active[p]` == 0 drops particle p (a rattler). `pinned` >= 0 fixes that particle's
// translation: the three rigid periodic translations are exact zero modes of K, and the load is
// orthogonal to them (every contact force acts on two particles with opposite signs), so fixing
// one particle loses nothing.
inline DofMap make_dofs(const std::vector<std::uint8_t>& active, bool rotations, std::int32_t pinned) {
  DofMap d;
  d.rotations = rotations;
  d.pinned = pinned;
  d.translation.assign(active.size(), -1);
  d.rotation.assign(active.size(), -1);
  for (std::size_t p = 0; p < active.size(); ++p) {
    if (!active[p]) continue;
    if (static_cast<std::int32_t>(p) != pinned) {
      d.translation[p] = d.size;
      d.size += 3;
    }
    if (rotations) {
      d.rotation[p] = d.size;
      d.size += 3;
    }
  }
  return d;
}

}  // namespace stiff
