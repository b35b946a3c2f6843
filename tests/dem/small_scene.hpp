#pragma once
// A small scene for engine tests, parsed from text like any user scene.
#include <string>

#include "libdem/protocol/scene.hpp"

namespace dem {

inline std::string small_scene_text(int count, double pressure, double friction,
                                    const std::string& relaxation = "fire", double ufr = 1e-3) {
  return "[scene]\nname = \"small\"\nseed = 11\nhistory_interval = 100\n"
         "[material]\nshear_modulus = 29e9\npoisson = 0.2\ndensity = 2500.0\n"
         "[particles]\ncount = " + std::to_string(count) + "\ndiameter = 2e-4\n"
         "[engine]\ntime_step_safety = 0.2\nskin = 0.1\n" +
         (relaxation == "fire" ? "relaxation = \"fire\"\n" : "relaxation = \"local_damping\"\ndamping = 0.7\n") +
         "[[stage]]\nkind = \"generate\"\nsolid_fraction = 0.3\n"
         "[[stage]]\nkind = \"compress\"\npressure = " + std::to_string(pressure) +
         "\nfriction = 0.0\nmax_inertial_number = 1e-2\nunbalanced_force_ratio = " + std::to_string(ufr) +
         "\npressure_tolerance = 1e-3\ncheckpoint = \"compressed\"\n"
         "[[stage]]\nkind = \"relax\"\nfriction = " + std::to_string(friction) +
         "\nunbalanced_force_ratio = " + std::to_string(ufr) + "\ncheckpoint = \"isotropic\"\n";
}

inline Scene small_scene(int count, double pressure, double friction, const std::string& relaxation = "fire",
                         double ufr = 1e-3) {
  return parse_scene(small_scene_text(count, pressure, friction, relaxation, ufr), "small.toml");
}

}  // namespace dem
