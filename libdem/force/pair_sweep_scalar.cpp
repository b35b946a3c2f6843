// The pair sweep one pair at a time (ScalarPack, libdem/force/simd/pack_scalar.hpp): the fallback for a
// CPU without AVX2, built with the library's baseline flags.
#include "libdem/force/simd/pack_scalar.hpp"
#include "libdem/force/simd/pair_kernel.hpp"

GRANSTIFF_DEFINE_PAIR_KERNELS(scalar, ScalarPack)
