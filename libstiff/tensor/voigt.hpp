#pragma once
// The six independent components of symmetric 3x3 tensors, in the order 11, 22, 33, 23, 13, 12.
// Strain column m is the unit symmetric strain E^(m): 1 on the diagonal entry, or 1/2 on both
// off-diagonal entries, so that the stress response to column m is A_ij(kl) directly.
#include <array>

#include "libdem/core/vec.hpp"

namespace stiff {

inline constexpr std::array<std::array<int, 2>, 6> voigt_pairs{{{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}}};

inline int voigt_index(int i, int j) {
  if (i == j) return i;
  return 6 - i - j;  // (1,2)->3, (0,2)->4, (0,1)->5
}

inline dem::Mat3 unit_strain(int m) {
  dem::Mat3 E = dem::Mat3::Zero();
  const auto [k, l] = voigt_pairs[m];
  if (k == l) {
    E(k, k) = 1.0;
  } else {
    E(k, l) = 0.5;
    E(l, k) = 0.5;
  }
  return E;
}

// The six components of a 3x3 tensor's symmetric part.
inline Eigen::Matrix<double, 6, 1> voigt_of_symmetric_part(const dem::Mat3& t) {
  Eigen::Matrix<double, 6, 1> v;
  for (int m = 0; m < 6; ++m) {
    const auto [i, j] = voigt_pairs[m];
    v[m] = 0.5 * (t(i, j) + t(j, i));
  }
  return v;
}

}  // namespace stiff
