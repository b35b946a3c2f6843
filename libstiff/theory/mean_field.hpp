#pragma once
// The statistical pair theory: each particle's environment seen from one of its contacts (the
// stiffness of its other contacts and their affine load) averaged over contacts of like
// orientation in the contact's own frame, and one pair problem per contact between the two mean
// environments. Orientation classes are bins of cos(theta) about the symmetry axis e3 (transversely
// isotropic states), or one class averaged about the contact normal (isotropic states).
#include "libstiff/solve/static_solve.hpp"
#include "libstiff/theory/estimate.hpp"
#include "libstiff/theory/pair_system.hpp"

namespace stiff {

// What a particle's other contacts give its pair problem: E (6x6 on its u, theta) and G (its
// rows of the strain load, (u, theta) x Voigt strain).
struct Environment {
  Matrix6 E = Matrix6::Zero();
  Matrix6 G = Matrix6::Zero();
};

// The frame of a direction m: rows e_theta, e_phi, m (a proper rotation taking m to e3).
Mat3 contact_frame(const Vec3& m);

// Components in a frame rotated by Q (v' = Q v): E' = Q E Q^T blockwise, G'(eps') = Q G(Q^T eps' Q).
Environment rotate(const Environment& environment, const Mat3& Q);

// The pair problem between environment A (seen along +n) and B (seen along -n) joined by the
// element `partner`: the contact's stress response S_E + S_q q and the solution q.
struct MeanFieldPair {
  Matrix6 A = Matrix6::Zero();
  PairSolution solution;
};
MeanFieldPair solve_mean_field_pair(const Environment& A, const Environment& B, const PairElement& partner,
                                    bool rotations);

enum class PartnerStiffness {
  class_mean,  // the pair's contact carries the mean tangent of its orientation class
  own,         // the pair's contact carries its own tangent
};

struct StatisticalOptions {
  int bins = 12;          // classes of cos(theta) in [-1, 1]
  bool isotropic = false; // one class, averaged about the normal (loses the organised slip of loading)
  PartnerStiffness partner = PartnerStiffness::class_mean;
};

TheoryEstimate statistical_estimate(const PairSystem& system, const SolveOptions& options,
                                    const StatisticalOptions& statistical = {});

}  // namespace stiff
