#pragma once
// A checkpoint's particles as an H5MD file for molecular-dynamics tools (MDAnalysis, VMD): the same
// frame as the checkpoint's own H5MD view, with lengths in nm (those readers know no metre) and unit
// attributes as variable-length strings (which h5py reads as text). The checkpoint itself stays SI.
#include <string>

#include "libdem/io/checkpoint.hpp"

namespace dem {

// Writes `path` through a temporary and a rename; refuses an existing file unless `overwrite`.
void export_h5md(const Checkpoint& checkpoint, const std::string& path, bool overwrite);

}  // namespace dem
