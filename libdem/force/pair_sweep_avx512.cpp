// The pair sweep on AVX512 lanes (libdem/force/simd/pack_avx512.hpp). Compiled with this instruction set's
// flags (libdem/CMakeLists.txt), called only when the CPU has them (forces.cpp).
#include "libdem/force/simd/pack_scalar.hpp"
#include "libdem/force/simd/pack_avx512.hpp"
#include "libdem/force/simd/pair_kernel.hpp"

GRANSTIFF_DEFINE_PAIR_KERNELS(avx512, Avx512Pack)
