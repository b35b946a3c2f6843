#pragma once
// The coefficients of the twist's cosine and sine series (carry_tangential in contact_law.hpp,
// and the SIMD pair sweep, libdem/force/simd/pair_kernel.hpp, which must compute the same bits), as
// reciprocals to multiply by: a division costs about ten products in the SIMD sweep.
namespace dem {

inline constexpr double twist_series_inv6 = 1.0 / 6.0, twist_series_inv24 = 1.0 / 24.0,
                        twist_series_inv120 = 1.0 / 120.0;

}  // namespace dem
