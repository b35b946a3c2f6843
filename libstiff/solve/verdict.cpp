// The verdict on a static solve: whether its A is determined by the network, and the warnings a
// reader needs to judge it (the network's state first, then what the solves met).
#include <sstream>

#include "libstiff/solve/steps.hpp"

namespace stiff {

namespace {

// Relative residual of the untethered system above which the load excites a floppy mode.
constexpr double excitation_residual = 1e-6;

}  // namespace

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

  for (const FloppyMode& f : R.floppy_modes)
    if (f.excited) R.defined = false;
  if (!quality.converged) R.defined = false;
  if (R.residual > excitation_residual + 10 * quality.solver_residual) R.defined = false;
  if (!R.defined && quality.converged)
    R.warnings.push_back("the strain load excites floppy modes (relative residual " + sci(R.residual) +
                         "): A is not determined by this network");
}

}  // namespace stiff
