#pragma once
// Rattlers: particles that cannot take part in the static response, removed iteratively (a
// particle that loses a neighbour to the removal may become one in turn).
#include <cstdint>
#include <vector>

#include "libstiff/network/network.hpp"

namespace stiff {

struct RattlerRemoval {
  std::vector<std::uint8_t> active_particle;  // 1: kept in the solve
  std::vector<std::uint8_t> active_contact;   // 1: both particles kept and the contact carries force
  std::size_t n_rattlers = 0;
  int passes = 0;
  int min_contacts = 0;
};

// A particle needs `min_contacts` force-carrying contacts (f_N > 0, K_N > 0) to be held: with
// rotational stiffness 2 (one contact cannot balance a non-zero force; two collinear ones can,
// leaving only the spin about their line, which floppy.hpp finds), without it d + 1 = 4.
// `min_contacts` <= 0 chooses by whether the network has rotations.
RattlerRemoval remove_rattlers(const ContactNetwork& network, int min_contacts = 0);

}  // namespace stiff
