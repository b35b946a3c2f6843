// The verdict on a static solve: whether its A is determined by the network, and the warnings a
// reader needs to judge it (the network's state first, then what the solves met).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "libstiff/solve/steps.hpp"

namespace stiff {

namespace {

// Relative residual of the untethered system above which the load excites a floppy mode.
constexpr double excitation_residual = 1e-6;

// How far above the largest affine component A may reach (prestress terms) before it is no answer.
constexpr double affine_bound = 10;
// Share of A_mm above which A rests on the tether, or on modes softer than the soft-mode spring.
constexpr double tether_share_limit = 1e-3;
// A near-isostatic packing near jamming legitimately leans on its soft modes (measured 3e-2 at 300
// spheres and p = 1 kPa, frictionless); two unequal spheres rolling on each other give 0.1-0.6.
constexpr double soft_mode_share_limit = 1e-1;
constexpr double soft_mode_share_warning = 1e-2;
// The soft-mode spring, relative to the mean diagonal entry of K.
constexpr double soft_mode_ratio = 1e-6;

}  // namespace

void measure_soft_shares(const Eigen::VectorXd& D, double stiffness, double volume, StaticSolveResult& R) {
  R.soft_mode_stiffness = soft_mode_ratio * stiffness;
  if (R.fluctuations.rows() != D.size()) return;
  double diagonal = 0;
  for (int m = 0; m < 6; ++m) diagonal = std::max(diagonal, std::abs(R.A(m, m)));
  for (int m = 0; m < 6; ++m) {
    // |x_m|^2 in the solver's unknowns (rotations as R_mean theta), where the tether acted.
    const double x2 = (D.cwiseInverse().asDiagonal() * R.fluctuations.col(m)).squaredNorm();
    if (!(x2 > 0)) continue;
    const double energy_scale = volume * std::max(std::abs(R.A(m, m)), 1e-12 * diagonal);
    const auto share = [&](double k) { return energy_scale > 0 ? k * x2 / energy_scale : INFINITY; };
    R.tether_share[m] = R.singular ? share(R.global_tether) : 0.0;
    R.soft_mode_share[m] = share(R.soft_mode_stiffness);
  }
}

std::string sci(double v) {
  std::ostringstream s;
  s.precision(3);
  s << std::scientific << v;
  return s.str();
}

void give_verdict(const SolveQuality& quality, StaticSolveResult& R) {
  std::vector<std::string> network;
  if (R.unbalanced_force_ratio > 1e-3)
    network.push_back("the network is not in equilibrium (unbalanced force ratio " + sci(R.unbalanced_force_ratio) +
                      "): the tangent is that of a non-equilibrium state");
  if (R.max_normal_stiffness > 1e5 * R.min_normal_stiffness)
    network.push_back("normal stiffnesses span " + sci(R.max_normal_stiffness / R.min_normal_stiffness) +
                      " (contacts with vanishing overlap): expect an ill-conditioned K");
  R.warnings.insert(R.warnings.begin(), network.begin(), network.end());

  // Relaxation can only lower the affine stiffness, up to the prestress terms: far above it, or not
  // finite, A is no answer whatever the residual says.
  const double affine = R.A_affine.cwiseAbs().maxCoeff(), largest = R.A.cwiseAbs().maxCoeff();
  if (!R.A.allFinite() || !R.A_affine.allFinite()) {
    R.defined = false;
    R.warnings.push_back("A is not finite: no stiffness of this network");
  } else if (largest > affine_bound * affine) {
    R.defined = false;
    R.warnings.push_back("A reaches " + sci(largest) + " Pa, " + sci(largest / affine) +
                         " times the affine (Voigt) stiffness it cannot exceed by much: A is not determined");
  }
  for (const FloppyMode& f : R.floppy_modes)
    if (f.excited) R.defined = false;
  if (!quality.converged) R.defined = false;
  if (R.residual > excitation_residual + 10 * quality.solver_residual) R.defined = false;
  if (!R.defined && quality.converged)
    R.warnings.push_back("the strain load excites floppy modes (relative residual " + sci(R.residual) +
                         "): A is not determined by this network");
  const double tether = *std::max_element(R.tether_share.begin(), R.tether_share.end());
  if (!(tether <= tether_share_limit)) {
    R.defined = false;
    R.warnings.push_back("the global tether carries " + sci(tether) + " of a diagonal component of A (limit " +
                         sci(tether_share_limit) + "): A is the tether's, not the network's");
  }
  const double soft = *std::max_element(R.soft_mode_share.begin(), R.soft_mode_share.end());
  const std::string soft_words = "a spring of " + sci(R.soft_mode_stiffness) +
                                 " N/m on every unknown would change a diagonal component of A by " + sci(soft);
  if (!(soft <= soft_mode_share_limit)) {
    R.defined = false;
    R.warnings.push_back("A rests on nearly floppy modes: " + soft_words + " (limit " + sci(soft_mode_share_limit) +
                         "): A is not determined by this network");
  } else if (soft > soft_mode_share_warning) {
    R.warnings.push_back("A leans on soft modes: " + soft_words);
  }
}

}  // namespace stiff
