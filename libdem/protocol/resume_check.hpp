#pragma once
// What a resume checks of a restart state against its scene, beyond what the checkpoint reader
// checks of the file alone: the counters are in range for the scene's stages, the star index
// agrees with the strain, the particles are the scene's (radius, mass and inertia re-derived),
// FIRE's variables lie where FIRE can take them, and nothing is near an overflow.
#include <string>

#include "libdem/core/state.hpp"
#include "libdem/protocol/scene.hpp"

namespace dem {

// Throws std::runtime_error "<where>: /parameters/restart/<field> ... (why)" on the first failure.
void check_restart_against_scene(const State& state, const Scene& scene, const std::string& where);

}  // namespace dem
