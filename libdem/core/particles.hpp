#pragma once
// Particles as a struct of arrays.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "libdem/core/vec.hpp"

namespace dem {

struct Particles {
  std::vector<Vec3> position;          // reduced coordinates s (x = H s); wrapped into [0,1) at
                                       // every neighbour-list build, free to drift between builds
  std::vector<Int3> image;             // periodic images crossed: unwrapped s = s + image
  std::vector<Vec3> velocity;          // fluctuation velocity (the affine field L x excluded), m/s
  std::vector<Vec3> angular_velocity;  // rad/s; empty when the scene has no tangential forces
  std::vector<double> radius, mass, inertia;
  std::vector<std::int64_t> id;
  // Net contact force and torque of the last force evaluation. Part of the state: velocity
  // Verlet's first half-kick needs them, and recomputing them after a restart would advance the
  // tangential history a second time.
  std::vector<Vec3> force, torque;

  std::size_t size() const { return radius.size(); }
  bool rotates() const { return !angular_velocity.empty(); }
};

// Solid spheres of one density: m = rho 4/3 pi R^3, I = 2/5 m R^2 (the radii must be set).
inline void set_solid_sphere_masses(Particles& p, double density) {
  p.mass.resize(p.size());
  p.inertia.resize(p.size());
  for (std::size_t a = 0; a < p.size(); ++a) {
    p.mass[a] = density * 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[a], 3);
    p.inertia[a] = 0.4 * p.mass[a] * p.radius[a] * p.radius[a];
  }
}

}  // namespace dem
