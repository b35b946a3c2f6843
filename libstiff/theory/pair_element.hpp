#pragma once
// One contact's share of the static solve's system, on the twelve unknowns of its two particles
// (u_i, theta_i, u_j, theta_j): its blocks of K, of the strain load L and of the stress
// sensitivities, taken from the same contact Jacobian the global assembly sums, so a pair problem
// built from these elements is exactly a principal sub-matrix of the assembled K.
#include <Eigen/Dense>

#include "libstiff/assembly/contact_jacobian.hpp"
#include "libstiff/assembly/assembly.hpp"

namespace stiff {

using Matrix12 = Eigen::Matrix<double, 12, 12>;
using Matrix12x6 = Eigen::Matrix<double, 12, 6>;
using Matrix6x12 = Eigen::Matrix<double, 6, 12>;

// Every entry is set by contact_element and material_element; a default-constructed element is
// uninitialised (so that a network's elements can be filled in parallel without a serial zeroing).
struct PairElement {
  Matrix12 K;             // -dR/dq (rows: residual of u_i, theta_i, u_j, theta_j)
  Matrix12x6 load;        // -dR/d eps, column m for the unit strain E^(m)
  Matrix6x12 stress_dofs; // d sigma / dq of this contact (Voigt rows)
  Matrix6 stress_strain;  // d sigma / d eps at q = 0 of this contact
  static PairElement zero();
};

// The element of contact c in the given slip state, prestress terms on or off as the assembly
// (without the -sigma tr(eps) volume term, which belongs to no contact).
PairElement contact_element(const ContactNetwork& network, std::size_t c, ContactState state, bool geometric);

// The prestress-free element of a contact law dF = -K slip at branch l with lever arms a_i, a_j, in a
// cell of volume V: what the mean-field theory uses for contacts that are not in the network.
PairElement material_element(const Mat3& K, const Vec3& l, double a_i, double a_j, double V);

}  // namespace stiff
