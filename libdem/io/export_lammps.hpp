#pragma once
// A state as LAMMPS input: a data file (atom_style sphere) and an input deck running the same
// contact law (pair granular: Hertz from E and nu, the Mindlin tangential spring, the Coulomb
// cap), which dumps what `granstiff import lammps` reads back (docs/import.md).
#include <string>

#include "libdem/io/checkpoint.hpp"

namespace dem {

struct LammpsDataOptions {
  bool tilt_line = false;   // write "xy xz yz" even when the tilts are 0 (so fix deform may shear the box)
  bool velocities = true;   // a Velocities section (translational and angular)
};

// Positions wrapped into the cell, H's upper triangle as LAMMPS's box (H must be upper triangular:
// a along x, b in the xy plane), densities from masses and radii. Writes through a temporary.
void write_lammps_data(const State& state, const std::string& title, const std::string& path,
                       const LammpsDataOptions& options = {});

// DIR/packing.data and DIR/in.granstiff (run: lmp -in in.granstiff -var steps N, also under mpirun).
// The deck's dumps at the end: DIR/atoms.dump and DIR/contacts.dump. Refuses existing files
// unless `overwrite`. Returns the two paths written.
std::pair<std::string, std::string> export_lammps(const Checkpoint& checkpoint, const std::string& source,
                                                  const std::string& dir, bool overwrite);

}  // namespace dem
