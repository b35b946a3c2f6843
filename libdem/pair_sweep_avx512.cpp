// The pair sweep on AVX512 lanes (libdem/simd/pack_avx512.hpp). Compiled with this instruction set's
// flags (libdem/CMakeLists.txt), called only when the CPU has them (forces.cpp).
#include "libdem/simd/pack_scalar.hpp"
#include "libdem/simd/pack_avx512.hpp"
#include "libdem/simd/pair_kernel.hpp"

namespace dem::sweep {

void sweep_avx512(const Input& in, std::int64_t begin, std::int64_t end, bool friction,
                  bool cell_moves, ChunkResult& out) {
  sweep<Avx512Pack>(in, begin, end, friction, cell_moves, out);
}

void pair_forces_avx512(const Input& in, std::int64_t begin, std::int64_t end, bool friction) {
  pair_forces<Avx512Pack>(in, begin, end, friction);
}

}  // namespace dem::sweep
