#pragma once
// A checkpoint as VTK's HDF5 format (VTKHDF 1.0 unstructured grids), which ParaView (5.10 and
// later) and VTK's vtkHDFReader open: grains.vtkhdf (one vertex per sphere), contacts.vtkhdf (one
// line per touching pair, drawn from the first sphere's centre along the branch vector, so contacts
// across the periodic boundary stay short) and cell.vtkhdf (the periodic cell as a hexahedron).
#include <string>
#include <vector>

#include "libdem/io/checkpoint.hpp"

namespace dem {

// Writes the three files into `dir` (created if missing), each through a temporary and a rename.
// Returns their paths. Refuses to overwrite an existing file unless `overwrite`.
std::vector<std::string> export_vtkhdf(const Checkpoint& checkpoint, const std::string& dir, bool overwrite);

}  // namespace dem
