#include "libstiff/solve/prepared_system.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "libstiff/network/plausibility.hpp"
#include "libstiff/solve/steps.hpp"
#include "libstiff/solve/stopwatch.hpp"

namespace stiff {

std::int32_t best_connected_particle(const ContactNetwork& net, const RattlerRemoval& rattlers) {
  std::vector<int> degree(net.n_particles(), 0);
  for (std::size_t c = 0; c < net.n_contacts(); ++c)
    if (rattlers.active_contact[c]) ++degree[net.first[c]], ++degree[net.second[c]];
  std::int32_t pinned = -1;
  int best = -1;
  for (std::size_t p = 0; p < net.n_particles(); ++p)
    if (rattlers.active_particle[p] && degree[p] > best) {
      best = degree[p];
      pinned = static_cast<std::int32_t>(p);
    }
  return pinned;
}

std::vector<std::uint8_t> cap_candidates(const ContactNetwork& net, const RattlerRemoval& rattlers) {
  std::vector<std::uint8_t> candidate(net.n_contacts(), 0);
  for (std::size_t c = 0; c < net.n_contacts(); ++c)
    candidate[c] = rattlers.active_contact[c] && net.sliding[c] && net.tangential_stiffness[c] > 0 &&
                   net.tangential_force[c].squaredNorm() > 0;
  return candidate;
}

NetworkSetup set_up_network(const ContactNetwork& net, const SolveOptions& opt, Timings& t) {
  check_finite(net);
  NetworkSetup s;
  const auto t0 = Clock::now();
  s.rattlers = remove_rattlers(net);
  t.rattlers += seconds_since(t0);
  const std::int32_t pinned = best_connected_particle(net, s.rattlers);
  if (pinned < 0)
    throw std::runtime_error("static solve: no particle is held by the network (all " +
                             std::to_string(net.n_particles()) + " are rattlers with fewer than " +
                             std::to_string(s.rattlers.min_contacts) + " contacts)");
  s.dofs = make_dofs(s.rattlers.active_particle, net.rotations(), pinned);
  s.candidate.assign(net.n_contacts(), 0);
  s.states.assign(net.n_contacts(), ContactState::sticking);
  if (opt.contacts == ContactMode::sliding) {
    s.candidate = cap_candidates(net, s.rattlers);
    if (opt.direction == Direction::loading)
      for (std::size_t c = 0; c < net.n_contacts(); ++c)
        if (s.candidate[c]) s.states[c] = ContactState::sliding;
  }
  return s;
}

PreparedSystem prepare_system(const ContactNetwork& net, const NetworkSetup& setup,
                              const std::vector<ContactState>& states, const SolveOptions& opt, Timings& t) {
  const DofMap& dofs = setup.dofs;
  auto t0 = Clock::now();
  AssemblyOptions aopt;
  aopt.geometric = opt.geometric;
  aopt.contact_state = states;
  aopt.contact_active = setup.rattlers.active_contact;
  PreparedSystem sys;
  {
    Assembly assembled = assemble(net, dofs, aopt);
    move_assembly(assembled, sys.assembly);
  }
  t.assembly += seconds_since(t0);

  t0 = Clock::now();
  const SparseMatrix& K = sys.assembly.K;
  sys.iterative = is_iterative(opt.backend);
  if (sys.iterative) {
    // A strain column whose load cancels to round-off (a lattice that relaxes affinely by symmetry)
    // is zero: an iteration to a relative residual would chase that noise along the floppy modes
    // for ever, where a direct solve returns noise / K, i.e. nothing. The scale is the load
    // before the contacts' contributions cancel: sqrt(sum_c (K_N |l|)^2).
    double gross = 0;
    for (std::size_t c = 0; c < net.n_contacts(); ++c)
      if (setup.rattlers.active_contact[c]) gross += std::pow(net.normal_stiffness[c] * net.branch[c].norm(), 2);
    gross = std::sqrt(gross);
    for (int m = 0; m < sys.assembly.load.cols(); ++m)
      if (sys.assembly.load.col(m).norm() <= 1e-13 * gross) sys.assembly.load.col(m).setZero();
  }
  const Eigen::MatrixXd& L = sys.assembly.load;
  // Rotations are measured in lengths (R_mean theta) for the floppy-mode search and the
  // factorisation, so that K's entries share one unit: otherwise the pivots differ by (R/1 m)^2
  // and every condition estimate would be dominated by the choice of units. The symmetric
  // scaling D K D keeps K's symmetry.
  for (double r : net.radius) sys.mean_radius += r;
  sys.mean_radius /= static_cast<double>(net.n_particles());
  sys.modes = find_spin_modes(K, L, dofs, sys.mean_radius);
  sys.K_solve = K;
  if (!sys.modes.empty()) tether_spin_modes(sys.K_solve, dofs, sys.modes, sys.mean_radius);
  t.floppy += seconds_since(t0);

  sys.D = Eigen::VectorXd::Ones(K.rows());
  if (dofs.rotations)
    for (std::size_t p = 0; p < dofs.rotation.size(); ++p)
      if (dofs.rotation[p] >= 0) sys.D.segment<3>(dofs.rotation[p]).setConstant(1.0 / sys.mean_radius);
  if (dofs.rotations)  // D K D, in place
    for (int c = 0; c < sys.K_solve.outerSize(); ++c)
      for (SparseMatrix::InnerIterator it(sys.K_solve, c); it; ++it) it.valueRef() *= sys.D[it.row()] * sys.D[c];
  sys.L_scaled = sys.D.asDiagonal() * L;
  // Block Jacobi works on each particle's unknowns together; multigrid on blocks of 6.
  sys.iterative_options = opt.iterative;
  if (opt.backend == Backend::gamg && !sys.iterative_options.rigid_blocks)
    sys.iterative_options.rigid_blocks = std::make_shared<const RigidBlocks>(rigid_blocks(net, dofs, sys.mean_radius));
  if (sys.iterative_options.block_starts.empty())
    for (std::size_t p = 0; p < dofs.translation.size(); ++p) {
      const std::int32_t first = dofs.translation[p] >= 0 ? dofs.translation[p] : dofs.rotation[p];
      if (first >= 0) sys.iterative_options.block_starts.push_back(first);
    }
  return sys;
}

PreparedSystem prepare_system(const ContactNetwork& net, const SolveOptions& opt) {
  Timings t;
  const NetworkSetup setup = set_up_network(net, opt, t);
  return prepare_system(net, setup, setup.states, opt, t);
}

}  // namespace stiff
