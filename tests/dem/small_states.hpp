#pragma once
// Hand-built states for tests: a few spheres in a periodic cell with the pair list and forces
// initialised by the engine's own routines.
#include "libdem/contact/contact_law.hpp"
#include "libdem/force/forces.hpp"
#include "libdem/force/neighbours.hpp"
#include "libdem/core/state.hpp"

namespace dem {

// Spheres of radius R at Cartesian positions in a cubic cell of side L, at rest.
inline State spheres_in_cell(const Material& m, double mu, double R, double L,
                             const std::vector<Vec3>& positions) {
  State s;
  s.friction = mu;
  s.cell.H = L * Mat3::Identity();
  s.reference_cell = s.cell.H;
  Particles& p = s.particles;
  const std::size_t n = positions.size();
  for (const Vec3& x : positions) p.position.push_back(s.cell.H.inverse() * x);
  p.image.assign(n, Int3::Zero());
  p.velocity.assign(n, Vec3::Zero());
  p.radius.assign(n, R);
  p.mass.assign(n, m.density * 4.0 / 3.0 * 3.14159265358979 * R * R * R);
  p.inertia.assign(n, 0.4 * p.mass[0] * R * R);
  for (std::size_t a = 0; a < n; ++a) p.id.push_back(static_cast<std::int64_t>(a));
  if (mu > 0) p.angular_velocity.assign(n, Vec3::Zero());
  s.pairs = build_pairs(p, s.cell, 0.1 * 2 * R);
  evaluate_forces(HertzMindlin::of(m, mu), Mat3::Zero(), 0.0, s);
  return s;
}

// Two spheres touching along z with the given overlap, in a cell wide enough for the search.
inline State two_spheres(const Material& m, double mu, double R, double overlap) {
  const double L = 20 * R;
  const Vec3 c(0.5 * L, 0.5 * L, 0.5 * L);
  return spheres_in_cell(m, mu, R, L, {c, c + Vec3(0, 0, 2 * R - overlap)});
}

}  // namespace dem
