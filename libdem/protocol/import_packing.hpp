#pragma once
// A packing made by another program (LAMMPS, LIGGGHTS, YADE, numpy arrays) made into a full
// granstiff state: the contacts found by our own neighbour search, the given tangential history
// attached to them, the pair forces evaluated by our contact law, and a scene that carries the
// material, so that inspect, solve and probe read the result like any checkpoint (docs/import.md).
#include <cstdint>
#include <string>
#include <vector>

#include "libdem/contact/contact_law.hpp"
#include "libdem/core/vec.hpp"
#include "libdem/io/checkpoint.hpp"

namespace dem {

// One contact as the other program lists it: particles by index into the packing's arrays, the
// periodic image of `second` (x_second + H shift - x_first is the branch vector, with the packing's
// own positions), and the tangential force on `second`, N.
struct ForeignContact {
  std::int64_t first = 0, second = 0;
  Int3 shift = Int3::Zero();
  Vec3 tangential_force = Vec3::Zero();
};

struct ForeignPacking {
  std::string source;          // the file, for messages
  Mat3 H = Mat3::Zero();       // columns are the cell vectors, m
  std::vector<Vec3> position;  // Cartesian, m (any periodic image)
  std::vector<double> radius;  // m
  std::vector<Vec3> velocity, angular_velocity;  // optional: empty means at rest
  std::vector<std::int64_t> id;                  // optional: empty means 0 .. N-1
  bool has_contacts = false;   // false: no history given (every contact starts with f_T = 0)
  std::vector<ForeignContact> contacts;
};

struct ImportSettings {
  Material material;
  double friction = 0;       // mu of the state (0: frictionless, no history kept)
  // An overlap beyond this fraction of the smaller radius is not a packing (a diameter read as a
  // radius, or the wrong unit): refused.
  double max_overlap = 0.05;
  std::string label = "imported";
};

struct ImportReport {
  std::size_t n_touching = 0;        // pairs of the packing that overlap
  std::size_t n_history = 0;         // of those, given a tangential force by the file
  std::size_t n_dropped_gaps = 0;    // listed contacts that do not touch (within the position precision)
  std::size_t n_capped = 0;          // given tangential forces above mu f_N, capped (sliding)
  double max_overlap_fraction = 0;   // largest overlap / smaller radius
};

// Throws std::invalid_argument naming the source, the particle or contact, and the value.
Checkpoint import_packing(const ForeignPacking& packing, const ImportSettings& settings, ImportReport* report = nullptr);

}  // namespace dem
