#pragma once
// LAMMPS (and LIGGGHTS) packings: a data file (atom_style sphere) or the last frame of a text dump with
// positions and radii or diameters, orthogonal or triclinic, periodic in x, y and z
// (docs/import.md gives the columns and the box conventions).
#include <string>

#include "libdem/protocol/import_packing.hpp"

namespace dem {

ForeignPacking read_lammps_data(const std::string& path);
ForeignPacking read_lammps_dump(const std::string& path);

// A data file (a line "N atoms" near the top) or a dump ("ITEM: TIMESTEP" first): read either.
ForeignPacking read_lammps_packing(const std::string& path);
bool is_lammps_dump(const std::string& path);  // its first line starts with "ITEM:"

// The contacts of a `dump local` written with the commands docs/import.md gives (columns patom1
// patom2, pair granular's tangential force on patom1 (pair/local p1 p2 p3) and x_1 - x_2 (p10 p11
// p12)), last frame, attached to `packing` (atom ids mapped to rows; the periodic shift taken from
// the dumped separation). The frame's timestep must be the atoms' (`atoms_timestep`, -1: unchecked).
void read_lammps_contacts(const std::string& path, ForeignPacking& packing, long long atoms_timestep = -1);
// LIGGGHTS: a `dump local` of `compute pair/gran/local id force_tangential` (id1 id2 periodic-flag,
// the tangential force on id1), last frame; the shift of each pair is its nearest image.
void read_liggghts_contacts(const std::string& path, ForeignPacking& packing, long long atoms_timestep = -1);
long long lammps_dump_timestep(const std::string& path);  // of the last frame

}  // namespace dem
