#pragma once
// The linear system the static solve hands to its backend, public so that the benchmarks factorise
// exactly what the solve does: rattlers out, the best-connected particle pinned, K and the six strain
// loads assembled for the assumed slip states, local spin modes tethered, rotations scaled by the
// mean radius (D K D, D L).
#include <cstdint>
#include <vector>

#include "libstiff/assembly/assembly.hpp"
#include "libstiff/network/floppy.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/network/rattlers.hpp"
#include "libstiff/solve/static_solve.hpp"

namespace stiff {

// The particle whose translation is pinned: the best-connected active one (the first of them), since
// pinning a particle held by two contacts would turn its local floppy mode (rotation about the
// chord, with a translation) into a collective one. -1 when no particle is held.
std::int32_t best_connected_particle(const ContactNetwork& network, const RattlerRemoval& rattlers);

// Contacts that may slide: at the cap (the network's sliding flags), with a tangential spring and force.
std::vector<std::uint8_t> cap_candidates(const ContactNetwork& network, const RattlerRemoval& rattlers);

// What the solve holds fixed for a network, whatever slip states it tries.
struct NetworkSetup {
  RattlerRemoval rattlers;
  DofMap dofs;                              // best_connected_particle pinned
  std::vector<std::uint8_t> candidate;      // cap_candidates (sliding mode), else none
  std::vector<ContactState> states;         // the slip states assumed first: candidates slide when loading
};

// Throws std::runtime_error when every particle is a rattler. Times the rattler removal.
NetworkSetup set_up_network(const ContactNetwork& network, const SolveOptions& options, Timings& timings);

// K X = L as the solver sees it.
struct PreparedSystem {
  Assembly assembly;             // K and L of the network, unscaled and untethered
  std::vector<FloppyMode> modes; // local spin modes, tethered in K_solve
  SparseMatrix K_solve;          // D (K + tethers) D
  Eigen::VectorXd D;             // 1 on translations, 1 / R_mean on rotations
  Eigen::MatrixXd L_scaled;      // D L
  double mean_radius = 0;
  IterativeOptions iterative_options;  // with the particles' blocks for block Jacobi
  bool iterative = false;              // options.backend is an iterative one
};

// The particles' blocks of K's unknowns and the packing's rigid-body motions, with rotations measured
// as `length` theta (the solve's scaling), for the gamg backend (rigid_blocks.cpp).
RigidBlocks rigid_blocks(const ContactNetwork& network, const DofMap& dofs, double length);

// The system for the slip states `states` (one per contact). Times the assembly and the floppy-mode
// search and tethering.
PreparedSystem prepare_system(const ContactNetwork& network, const NetworkSetup& setup,
                              const std::vector<ContactState>& states, const SolveOptions& options, Timings& timings);

// The first system static_solve(network, options) factorises (the assumed slip states of `options`).
PreparedSystem prepare_system(const ContactNetwork& network, const SolveOptions& options);

}  // namespace stiff
