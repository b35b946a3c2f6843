#pragma once
// Local floppy modes: spins a particle can make without loading any contact (the spin of a
// particle held by two contacts about the line through them; spins about a sliding contact's
// free direction). Their columns of K vanish, so K is singular; they are tethered (a spring on
// that spin alone), which changes nothing else when the load does not excite them.
#include <vector>

#include "libstiff/assembly.hpp"

namespace stiff {

struct FloppyMode {
  std::int32_t particle = -1;
  Vec3 axis = Vec3::Zero();      // unit spin axis
  double load_projection = 0;    // max over strain columns |axis . L_theta| / max |L|
  bool excited = false;          // the load drives it: A is not defined by the network alone
};

// Spins v of a particle with |K v| <= tolerance * (its largest rotational stiffness) |v|.
std::vector<FloppyMode> find_spin_modes(const SparseMatrix& K, const Eigen::MatrixXd& load, const DofMap& dofs,
                                        double tolerance = 1e-9);

// Adds `stiffness` v v^T on each mode's spin block; returns the tether's stiffness used.
void tether_spin_modes(SparseMatrix& K, const DofMap& dofs, const std::vector<FloppyMode>& modes);

}  // namespace stiff
