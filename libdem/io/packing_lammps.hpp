#pragma once
// LAMMPS packings: a data file (atom_style sphere) or the last frame of a text dump with
// positions and radii or diameters, orthogonal or triclinic, periodic in x, y and z
// (docs/import.md gives the columns and the box conventions).
#include <string>

#include "libdem/protocol/import_packing.hpp"

namespace dem {

ForeignPacking read_lammps_data(const std::string& path);
ForeignPacking read_lammps_dump(const std::string& path);

// A data file (a line "N atoms" near the top) or a dump ("ITEM: TIMESTEP" first): read either.
ForeignPacking read_lammps_packing(const std::string& path);

}  // namespace dem
