#pragma once
// The system static_solve hands to its backend (libstiff/solve/static_solve.cpp, solve_columns), for the
// benchmarks' bare factor-and-solve calls: rattlers out, the best-connected particle pinned,
// floppy spins tethered, rotations scaled by the mean radius (D K D, D L).
#include <vector>

#include "libstiff/assembly/assembly.hpp"
#include "libstiff/network/floppy.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/network/rattlers.hpp"

namespace bench {

struct PreparedSystem {
  stiff::SparseMatrix K;
  Eigen::MatrixXd B;
  stiff::DofMap dofs;
};

// The numbering static_solve uses: pinned is the best-connected active particle.
inline stiff::DofMap static_solve_dofs(const stiff::ContactNetwork& net, const stiff::RattlerRemoval& rat) {
  std::vector<int> degree(net.n_particles(), 0);
  for (std::size_t c = 0; c < net.n_contacts(); ++c)
    if (rat.active_contact[c]) ++degree[net.first[c]], ++degree[net.second[c]];
  std::int32_t pinned = -1;
  for (std::size_t q = 0; q < net.n_particles(); ++q)
    if (rat.active_particle[q] && (pinned < 0 || degree[q] > degree[pinned])) pinned = static_cast<std::int32_t>(q);
  return stiff::make_dofs(rat.active_particle, net.rotations(), pinned);
}

inline PreparedSystem prepare_system(const stiff::ContactNetwork& net, bool geometric) {
  const stiff::RattlerRemoval rat = stiff::remove_rattlers(net);
  PreparedSystem p;
  p.dofs = static_solve_dofs(net, rat);
  stiff::AssemblyOptions ao;
  ao.geometric = geometric;
  ao.contact_active = rat.active_contact;
  stiff::Assembly as = stiff::assemble(net, p.dofs, ao);
  double mean_radius = 0;
  for (double r : net.radius) mean_radius += r;
  mean_radius /= static_cast<double>(net.n_particles());
  auto modes = stiff::find_spin_modes(as.K, as.load, p.dofs, mean_radius);
  if (!modes.empty()) stiff::tether_spin_modes(as.K, p.dofs, modes, mean_radius);
  Eigen::VectorXd D = Eigen::VectorXd::Ones(as.K.rows());
  if (p.dofs.rotations)
    for (std::size_t q = 0; q < p.dofs.rotation.size(); ++q)
      if (p.dofs.rotation[q] >= 0) D.segment<3>(p.dofs.rotation[q]).setConstant(1.0 / mean_radius);
  for (int c = 0; c < as.K.outerSize(); ++c)
    for (stiff::SparseMatrix::InnerIterator it(as.K, c); it; ++it) it.valueRef() *= D[it.row()] * D[c];
  p.K.swap(as.K);
  p.B = D.asDiagonal() * as.load;
  return p;
}

}  // namespace bench
