// Writes a copy of a checkpoint with one field made implausible, for the command line's checks of
// bad input: edit_checkpoint IN OUT EDIT, EDIT one of
//   scale-cell      the cell scaled by 1e-100 (reduced positions kept: det > 0 still)
//   absurd-history  one touching pair's stored tangential force set to 1e150 N
//   self-pair       pair 0 made a pair of particle 0 with its own image (shift 1 0 0)
//   zero-time-step  time_step 0
//   no-pair-forces  every stored pair force and overlap cleared (as if never evaluated)
//   frictionless    friction 0 and no tangential history (a frictionless state)
#include <cstdio>
#include <exception>
#include <string>

#include "libdem/force/neighbours.hpp"
#include "libdem/io/checkpoint.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s IN.h5 OUT.h5 EDIT\n", argv[0]);
    return 2;
  }
  try {
    dem::Checkpoint c = dem::read_checkpoint(argv[1]);
    dem::State& s = c.state;
    const std::string edit = argv[3];
    if (edit == "scale-cell") {
      s.cell.H *= 1e-100;
    } else if (edit == "absurd-history") {
      std::size_t k = 0;
      while (k < s.pairs.size() && !(s.pair_forces.overlap[k] > 0)) ++k;
      if (k == s.pairs.size() || s.history.tangential_force.size() != s.pairs.size()) throw std::runtime_error("no touching pair with history");
      const dem::Vec3 n = s.history.normal[k];
      s.history.tangential_force[k] = 1e150 * n.cross(dem::Vec3(n.y(), n.z(), n.x()) - n).normalized();
    } else if (edit == "self-pair") {
      s.pairs.second[0] = s.pairs.first[0];
      s.pairs.shift[0] = dem::Int3(1, 0, 0);
      dem::build_adjacency(s.pairs, s.particles.size());  // the reader checks it against the pairs
    } else if (edit == "zero-time-step") {
      s.time_step = 0;
    } else if (edit == "no-pair-forces") {
      for (std::size_t k = 0; k < s.pairs.size(); ++k) {
        s.pair_forces.overlap[k] = -1e-9;
        s.pair_forces.normal_force[k] = 0;
        s.pair_forces.force[k].setZero();
      }
    } else if (edit == "frictionless") {
      s.friction = 0;
      s.history = dem::ContactHistory{};
      s.particles.angular_velocity.clear();
    } else {
      throw std::runtime_error("unknown edit '" + edit + "'");
    }
    dem::write_checkpoint(argv[2], s, c.observables, c.meta);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edit_checkpoint: %s\n", e.what());
    return 1;
  }
  return 0;
}
