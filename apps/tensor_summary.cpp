#include "apps/tensor_summary.hpp"

#include <cstdio>

namespace granstiff {

void print_mandel(const stiff::Matrix6& A) {
  std::printf("  A (Mandel: 11 22 33 23 13 12, sqrt2 on shear rows/columns), GPa:\n");
  const stiff::Matrix6 m = stiff::to_mandel(A);
  for (int i = 0; i < 6; ++i) {
    std::printf("   ");
    for (int k = 0; k < 6; ++k) std::printf(" %10.5f", m(i, k) / 1e9);
    std::printf("\n");
  }
}

void print_ti_constants(const nlohmann::json& j) {
  const auto& ti = j["ti_constants"];
  std::printf("  closest transversely isotropic (axis 3, %d constants), GPa: A1111 %.5f A3333 %.5f A1122 %.5f "
              "A1133 %.5f A3311 %.5f A2323 %.5f A1212 %.5f\n",
              j["ti_n_constants"].get<int>(), ti["A1111"].get<double>() / 1e9, ti["A3333"].get<double>() / 1e9,
              ti["A1122"].get<double>() / 1e9, ti["A1133"].get<double>() / 1e9, ti["A3311"].get<double>() / 1e9,
              ti["A2323"].get<double>() / 1e9, ti["A1212"].get<double>() / 1e9);
}

}  // namespace granstiff
