#pragma once
// Finite-difference Jacobians of libdem's own residual (apply_increment), block by block, for
// comparison with libstiff's assembly on the full unknown set (no rattlers, nothing pinned).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "libstiff/assembly/assembly.hpp"
#include "tests/stiff/packings.hpp"

namespace stiff_test {

struct FdJacobian {
  Eigen::MatrixXd K;     // -dR/dq
  Eigen::MatrixXd load;  // -dR/d epsilon, 6 columns
  Eigen::MatrixXd stress_dofs;    // 6 x dof
  Eigen::MatrixXd stress_strain;  // 6 x 6
  std::vector<std::uint8_t> tested;  // per column of [q, epsilon]: 1 if differenced
};

struct FdOptions {
  double translation_step = 0;  // m
  double rotation_step = 0;     // rad
  double strain_step = 0;
  // Central differences, or (for contacts at the Coulomb cap) one-sided second-order
  // differences in whichever sign keeps every sliding contact at the cap and every sticking
  // contact below it, so the derivative is that of the branch the assembly assumes.
  bool one_sided = false;
  // Per pair of the pair list: the slip branch (1 at the cap) the one-sided difference must stay
  // on; empty = the branch of the base state's history (loading: sliding contacts keep sliding).
  std::vector<std::uint8_t> expected_sliding;
};

FdJacobian finite_difference_jacobian(const dem::State& base, const dem::HertzMindlin& law, bool rotations,
                                      const FdOptions& options);

// max |a - b| over the rows/columns selected, relative to max |b| over them.
struct BlockError {
  std::string name;
  double error = 0, scale = 0;
};
std::vector<BlockError> compare_blocks(const FdJacobian& fd, const stiff::Assembly& assembled, bool rotations,
                                       std::size_t n_particles);

}  // namespace stiff_test
