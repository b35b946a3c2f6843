#pragma once
// The "arrays" import format: an HDF5 file of plain numpy-like arrays (docs/import.md), the
// simplest way in for a packing from any program (h5py: one create_dataset per array).
#include <string>

#include "libdem/protocol/import_packing.hpp"

namespace dem {

// Reads positions, radii, cell, optional velocities and contacts. Any integer or float width is
// accepted (converted by HDF5); shapes are checked; errors name the file, dataset and value.
ForeignPacking read_packing_arrays(const std::string& path);

}  // namespace dem
