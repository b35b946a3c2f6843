#pragma once
// The static solve on the contact states a DEM probe saw: for each probe column, the sliding
// (loading) solve that assumes exactly the contacts that column flagged sliding. Where the
// solve's own consistent active set and the probe disagree (contacts just inside the cone that a
// finite probe pushes onto it, contacts that slip while the probe relaxes), this separates the
// difference of contact states from the difference of methods.
#include <array>
#include <cstdint>
#include <vector>

#include "libdem/protocol/probe.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/solve/static_solve.hpp"

namespace stiff {

// The network with exactly the contacts whose particle pair is in `sorted_keys` (dem::pair_key)
// marked sliding.
ContactNetwork with_sliding_pairs(const ContactNetwork& net, const std::vector<std::uint64_t>& sorted_keys);

struct ProbeSetSolve {
  Matrix6 A = Matrix6::Zero();           // column m from the solve on probe column m's sliding set
  std::array<std::size_t, 6> n_sliding{};  // contacts assumed sliding in column m
  std::array<bool, 6> defined{};
};

// `net`: the network of the state the probes started from (ProbeResult::start). Columns the
// probe did not run are left zero.
ProbeSetSolve solve_on_probe_sliding_sets(const ContactNetwork& net, const dem::ProbeResult& probes, SolveOptions options);

}  // namespace stiff
