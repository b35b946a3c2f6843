#pragma once
// Local floppy modes: rigid motions of one particle that load none of its contacts, so that its
// columns of K are linearly dependent and K is singular. Examples: the spin of a particle held by
// two diametrically opposite contacts about the line through them; the rotation of a particle
// held by two contacts anywhere about the chord through the two contact points (a spin plus the
// translation of the centre that keeps both contact points still); spins and slips along a
// sliding contact's free direction; without rotations, the translation of a particle whose
// contacts are coplanar. They are tethered (a spring on that motion alone), which changes nothing
// else when the load does not excite them.
#include <vector>

#include "libstiff/assembly/assembly.hpp"

namespace stiff {

struct FloppyMode {
  std::int32_t particle = -1;
  Vec3 axis = Vec3::Zero();         // unit spin axis (zero for a pure translation)
  Vec3 translation = Vec3::Zero();  // centre's translation per unit spin, m/rad: zero for a spin about
                                    // the centre; c x axis for a rotation about an axis through the
                                    // point c (relative to the centre). A unit vector when axis = 0.
  double load_projection = 0;       // max over strain columns of the force on the mode that A would need
                                    // from outside the network, / max |L| (scaled units): |v . L| for a
                                    // symmetric K; after a solve, the force its tether carries
  bool excited = false;             // the load drives it (load_projection > 1e-9): A is not defined by
                                    // the network alone
  double tether = 0;                // stiffness of its tether (scaled units), set by tether_spin_modes
};

// Motions v of a single particle (its translation and rotation unknowns together, the rotation
// measured as `length` theta so that both share one unit) with |K v| <= tolerance * s |v|,
// s = the particle's largest diagonal entry of K in those units. K and load are in the same
// (unscaled) units as assemble() gives them; `length` is a typical radius.
std::vector<FloppyMode> find_spin_modes(const SparseMatrix& K, const Eigen::MatrixXd& load, const DofMap& dofs,
                                        double length, double tolerance = 1e-9);

// Adds s v v^T on each mode's block (s and v as above, same `length`); records s in the mode.
void tether_spin_modes(SparseMatrix& K, const DofMap& dofs, std::vector<FloppyMode>& modes, double length);

// After solving the tethered system (K + sum s v v^T) x = load: the force each tether carries,
// s |v . x| / max |load| (scaled units), becomes the mode's load_projection, and `excited` is set
// from it. This is exact whether or not K is symmetric: the tether carries no force exactly when
// x also solves the untethered system. (For a non-symmetric K the projection of the load on the
// right null vector v, which find_spin_modes reports, is not the solvability condition: that is
// the left null vector's.)
// `tethered_residual` (scaled units, as the solver saw the system: (K + tethers) x - load), when
// the solve was inexact: a mode is excited only when its tether's force exceeds the uncertainty
// |v . r| that the residual puts on it (for a symmetric K exactly the error of that force).
void measure_mode_excitation(std::vector<FloppyMode>& modes, const DofMap& dofs, const Eigen::MatrixXd& x,
                             const Eigen::MatrixXd& load, double length,
                             const Eigen::MatrixXd* tethered_residual = nullptr);

}  // namespace stiff
