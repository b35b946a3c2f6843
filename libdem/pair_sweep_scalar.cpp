// The pair sweep one pair at a time (ScalarPack, libdem/simd/pack_scalar.hpp): the fallback for a
// CPU without AVX2, built with the library's baseline flags.
#include "libdem/simd/pack_scalar.hpp"
#include "libdem/simd/pair_kernel.hpp"

namespace dem::sweep {

void sweep_scalar(const Input& in, std::int64_t begin, std::int64_t end, bool friction,
                  bool cell_moves, ChunkResult& out) {
  sweep<ScalarPack>(in, begin, end, friction, cell_moves, out);
}

void pair_forces_scalar(const Input& in, std::int64_t begin, std::int64_t end, bool friction) {
  pair_forces<ScalarPack>(in, begin, end, friction);
}

}  // namespace dem::sweep
