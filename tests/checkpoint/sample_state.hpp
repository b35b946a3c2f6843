#pragma once
// A hand-built state for the checkpoint tests: a few particles in a triclinic periodic cell with
// every array filled with distinct, non-round values (no engine involved), so a field that is
// dropped, swapped or rounded on the way through the file shows up.
#include <cmath>
#include <random>
#include <sstream>

#include "libdem/io/checkpoint.hpp"

namespace granstiff_test {

struct Sample {
  dem::State state;
  dem::Observables observables;
  dem::CheckpointMeta meta;
};

// Fractional part of k times the golden ratio: well spread, never round.
inline double spread(int k) {
  const double x = 0.6180339887498949 * (k + 1);
  return x - std::floor(x);
}

inline dem::Vec3 vec(int k, double scale) {
  return {scale * (spread(3 * k) - 0.5), scale * (spread(3 * k + 1) - 0.5),
          scale * (spread(3 * k + 2) - 0.5)};
}

inline dem::Mat3 mat(int k, double diag, double off) {
  dem::Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = (i == j ? diag : 0.0) + off * (spread(9 * k + 3 * i + j) - 0.5);
  return m;
}

inline Sample make_sample(bool friction, int n = 7) {
  Sample out;
  dem::State& s = out.state;
  s.cell.H = mat(0, 2.0e-3, 2.0e-4);  // ~2 mm triclinic cell, columns = cell vectors
  s.reference_cell = mat(1, 2.1e-3, 1.0e-4);
  s.strain = mat(2, 0.0, 1.0e-2);
  dem::Particles& p = s.particles;
  for (int k = 0; k < n; ++k) {
    // Reduced positions in [0,1) except one that drifted just outside since the last build.
    dem::Vec3 pos(spread(5 * k), spread(5 * k + 1), spread(5 * k + 2));
    if (k == 2) pos.x() = -1.25e-4;
    p.position.push_back(pos);
    p.image.push_back(dem::Int3(k - 3, 2 * k - 1, -k));
    p.velocity.push_back(vec(k, 1.0e-2));
    if (friction) p.angular_velocity.push_back(vec(k + 50, 3.0));
    p.radius.push_back(1.0e-4 * (1.0 + 0.1 * spread(7 * k)));
    p.mass.push_back(1.0e-8 * (1.0 + spread(7 * k + 1)));
    p.inertia.push_back(1.0e-17 * (1.0 + spread(7 * k + 2)));
    p.id.push_back(1000 + 7 * k);
    p.force.push_back(vec(k + 100, 1.0e-3));
    p.torque.push_back(vec(k + 150, 1.0e-7));
  }
  dem::PairList& pl = s.pairs;
  for (int k = 0; k < n - 1; ++k) {
    // first > second on odd pairs: the order is not assumed anywhere.
    pl.first.push_back(k % 2 ? k + 1 : k);
    pl.second.push_back(k % 2 ? k : k + 1);
    pl.shift.push_back(dem::Int3(k % 3 - 1, (k + 1) % 3 - 1, 0));
  }
  for (int k = 0; k < n; ++k) pl.position_at_build.push_back(p.position[k] - vec(k + 200, 1e-5));
  pl.cell_at_build = mat(3, 2.0e-3, 2.0e-4);
  pl.skin = 2.5e-5;
  pl.max_radius = 1.1e-4;
  dem::build_adjacency(pl, p.size());

  const std::size_t np = pl.size();
  for (std::size_t k = 0; k < np; ++k) {
    const bool touching = k % 3 != 1;  // some pairs of the list are not in contact
    const dem::Vec3 n_k = vec(static_cast<int>(k) + 300, 1.0).normalized();
    const double overlap = touching ? 1.0e-6 * (1.0 + spread(static_cast<int>(k))) : -3.0e-6;
    const double fn = touching ? 0.5 + spread(static_cast<int>(k) + 1) : 0.0;
    dem::Vec3 ft = vec(static_cast<int>(k) + 400, 0.1);
    ft -= n_k * n_k.dot(ft);
    if (friction) {
      s.history.tangential_force.push_back(touching ? ft : dem::Vec3::Zero());
      s.history.normal.push_back(touching ? n_k : dem::Vec3::Zero());
      s.history.sliding.push_back(touching && k % 2 ? 1 : 0);  // a pair out of contact never slides
    }
    s.pair_forces.force.push_back(fn * n_k + (friction && touching ? ft : dem::Vec3::Zero()));
    s.pair_forces.normal.push_back(n_k);
    s.pair_forces.normal_force.push_back(fn);
    s.pair_forces.overlap.push_back(overlap);
    s.pair_forces.distance.push_back(2.0e-4 - overlap);
  }
  s.servo.strain_rate = mat(4, -1.0e-3, 1.0e-4);
  s.servo.mode = 2;
  s.friction = friction ? 0.3 : 0.0;
  s.time_step = 1.234567890123e-8;
  s.fire.alpha = 0.0731;
  s.fire.step_factor = 1.77;
  s.fire.downhill_steps = 42;
  s.time = 0.1 + 1.0 / 3.0;
  s.step = 123456789012;
  s.stage_index = 3;
  s.stage_step = 4567;
  std::mt19937_64 rng(20240601);
  rng.discard(1000);
  std::ostringstream rng_text;
  rng_text << rng;
  s.rng_state = rng_text.str();

  dem::Observables& o = out.observables;
  o.step = s.step;
  o.time = s.time;
  o.stress = mat(5, -1.0e5, 1.0e4);
  o.stress_normal = mat(6, -0.9e5, 1.0e4);
  o.stress_tangential = mat(7, -0.1e5, 1.0e3);
  o.pressure = 1.0e5 + 1.0 / 7.0;
  o.q = 2.0e3 + 1.0 / 9.0;
  o.q_normal = 1.9e3 + 1.0 / 11.0;
  o.q_tangential = 0.1e3 + 1.0 / 13.0;
  o.strain = mat(8, -1.0e-3, 1.0e-4);
  o.volume_strain = 3.0e-3 + 1e-17;
  o.shear_strain = 1.5e-4 + 1e-19;
  o.solid_fraction = 0.6381;
  o.n_contacts = 4;
  o.n_rattlers = 1;
  o.coordination = 8.0 / 7.0;
  o.coordination_no_rattlers = 8.0 / 6.0;
  o.sliding_fraction = 0.25;
  o.fabric = mat(9, 1.0 / 3.0, 0.01);
  o.unbalanced_force_ratio = 1.0e-5 / 3.0;
  o.kinetic_energy = 1.0e-12 / 7.0;

  dem::CheckpointMeta& m = out.meta;
  m.scene_text =
      "# a scene\n[material]\nshear_modulus = 29e9\nname = \"glass \xcf\x86\"\n\n[stages]\n";
  m.scene_path = "scenes/example.toml";
  m.label = friction ? "star-3" : "isotropic";
  m.material.shear_modulus = 29e9 + 1.0;
  m.material.poisson = 0.2 + 1e-12;
  m.material.density = 2500.5;
  if (friction) m.star_point = dem::StarPoint{3, 1.5e-4, 0.05 + 1e-15, 1.0e5 + 0.5, 2.0e3 - 0.5};
  return out;
}

}  // namespace granstiff_test
