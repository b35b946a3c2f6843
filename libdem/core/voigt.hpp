#pragma once
// The one Voigt convention of the project (the DEM probes and the static solve both use it): the
// six independent components of a symmetric 3x3 tensor in the order 11, 22, 33, 23, 13, 12, with no
// weights. Strain column m is the unit symmetric strain E^(m): 1 on its diagonal entry, or 1/2 on
// both off-diagonal entries, so that the stress response to column m is A_ij(kl) directly and an
// increment h of a shear column is an engineering shear strain h.
#include <array>

#include "libdem/core/vec.hpp"

namespace dem {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

inline constexpr std::array<std::array<int, 2>, 6> voigt_pairs{{{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}}};
inline constexpr std::array<const char*, 6> voigt_names{"11", "22", "33", "23", "13", "12"};

// The component of pair (i, j), either order.
inline int voigt_index(int i, int j) {
  if (i == j) return i;
  return 6 - i - j;  // (1,2)->3, (0,2)->4, (0,1)->5
}

inline Mat3 unit_strain(int m) {
  Mat3 E = Mat3::Zero();
  const auto [k, l] = voigt_pairs.at(static_cast<std::size_t>(m));
  if (k == l) {
    E(k, k) = 1.0;
  } else {
    E(k, l) = 0.5;
    E(l, k) = 0.5;
  }
  return E;
}

// The six components of a 3x3 tensor's symmetric part.
inline Vector6 voigt_of_symmetric_part(const Mat3& t) {
  Vector6 v;
  for (std::size_t m = 0; m < 6; ++m) {
    const auto [i, j] = voigt_pairs[m];
    v[static_cast<Eigen::Index>(m)] = 0.5 * (t(i, j) + t(j, i));
  }
  return v;
}

}  // namespace dem
