#pragma once
// Physical plausibility of a state before it is linearised or probed: what the DEM could have made.
// A checkpoint that passes the reader's format checks can still be no packing at all (a cell scaled
// by 1e-100, a particle larger than the cell, an absurd stored tangential force); solving it gives
// NaN or 1e180 Pa that look like answers. These checks refuse such a state with the field and value.
#include <string>

#include "libdem/contact/contact_law.hpp"
#include "libdem/core/state.hpp"
#include "libstiff/network/network.hpp"

namespace stiff {

// Throws std::invalid_argument naming the field, the entry and the value when
// - the cell's face width along some cell vector is not more than the largest diameter (a particle
//   could touch its own periodic image, which libdem's neighbour search cannot represent),
// - a pair joins a particle with itself (its own periodic image),
// - a touching pair overlaps by half the smaller radius or more (far outside Hertz's small strains),
// - a stored tangential force is not finite or exceeds the Coulomb cap mu f_N of its overlap under
//   `law` (f_N the Hertz force of the overlap the positions give).
void check_plausible_state(const dem::State& state, const dem::HertzMindlin& law);

// Throws std::invalid_argument naming the contact (or particle) and the quantity when a number of
// the network is not finite, or a stiffness or normal force is negative: the solve would carry a
// NaN through rattler removal and the factorisation into a finite-looking A.
void check_finite(const ContactNetwork& network);

// For a reader that takes the stored pair forces as they are (the DEM probes start from them): throws
// std::invalid_argument when they are missing or are not those of the positions (a pair touching by
// its positions with no stored overlap, or the other way round), and when the time step is not a
// positive finite number.
void check_stored_forces(const dem::State& state);

}  // namespace stiff
