#pragma once
// libstiff's names for libdem's Voigt convention (libdem/core/voigt.hpp): the static solve's
// tensors and the DEM probes' must share one order and one set of factors.
#include "libdem/core/voigt.hpp"

namespace stiff {

using dem::unit_strain;
using dem::voigt_index;
using dem::voigt_names;
using dem::voigt_of_symmetric_part;
using dem::voigt_pairs;

}  // namespace stiff
