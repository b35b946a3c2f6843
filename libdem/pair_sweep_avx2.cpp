// The pair sweep on AVX2 lanes (libdem/simd/pack_avx2.hpp). Compiled with this instruction set's
// flags (libdem/CMakeLists.txt), called only when the CPU has them (forces.cpp).
#include "libdem/simd/pack_scalar.hpp"
#include "libdem/simd/pack_avx2.hpp"
#include "libdem/simd/pair_kernel.hpp"

namespace dem::sweep {

void sweep_avx2(const Input& in, std::int64_t begin, std::int64_t end, bool friction,
                  bool cell_moves, ChunkResult& out) {
  sweep<Avx2Pack>(in, begin, end, friction, cell_moves, out);
}

void pair_forces_avx2(const Input& in, std::int64_t begin, std::int64_t end, bool friction) {
  pair_forces<Avx2Pack>(in, begin, end, friction);
}

}  // namespace dem::sweep
