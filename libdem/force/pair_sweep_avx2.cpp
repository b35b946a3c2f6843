// The pair sweep on AVX2 lanes (libdem/force/simd/pack_avx2.hpp). Compiled with this instruction set's
// flags (libdem/CMakeLists.txt), called only when the CPU has them (forces.cpp).
#include "libdem/force/simd/pack_scalar.hpp"
#include "libdem/force/simd/pack_avx2.hpp"
#include "libdem/force/simd/pair_kernel.hpp"

GRANSTIFF_DEFINE_PAIR_KERNELS(avx2, Avx2Pack)
