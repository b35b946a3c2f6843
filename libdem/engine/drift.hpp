#pragma once
// The first half of the DEM step on plain arrays (Engine::kick_and_drift, undamped case): per
// particle the half-kick v += (dt / 2m) F, w += (dt / 2I) T, the drift s += dt H^-1 v, the
// squared Cartesian displacement |H (s - s_build)|^2 since the pair list was built (the rebuild
// criterion), and the pair sweep's record of the particle (pair_sweep.hpp, Input::grain).
//
// Two versions, as for the pair sweep: one on doubles (drift_scalar.cpp, baseline flags) and one
// on eight particles per AVX-512 register (drift_avx512.cpp). Both do the same operations in the
// same order, written out here (no FMA contraction), so they agree bitwise:
//   v_c = v_c + kv * F_c,  w_c = w_c + kw * T_c                       (kv, kw: kick_factor)
//   u_r = (Hi_r0 v_0 + Hi_r1 v_1) + Hi_r2 v_2,   s_r = s_r + dt * u_r
//   d_c = s_c - s_build_c,  e_r = (H_r0 d_0 + H_r1 d_1) + H_r2 d_2
//   |e|^2 = (e_0 e_0 + e_1 e_1) + e_2 e_2
// Free of Eigen and the standard library for the reason pair_sweep.hpp gives.
#include <cstdint>

namespace dem::sweep {

struct DriftInput {
  double* position;          // s, 3 per particle
  double* velocity;          // v, 3 per particle
  double* angular_velocity;  // w, 3 per particle; null when the particles do not rotate
  const double* force;       // 3 per particle
  const double* torque;      // 3 per particle (read only with angular_velocity)
  const double* kick_factor; // half_dt / m, half_dt / I per particle (Engine::kick_factors)
  const double* position_at_build;
  const double* radius;
  double* grain;             // the sweep's records: s, R (stride 4) or s, R, v, 0, w, 0 x 5 (16)
  int grain_stride;          // 16 needs angular_velocity
  double dt;
  double H_inv[9];           // cell after the step, inverse, row-major
  double H[9];               // cell after the step, row-major
};

// The largest |H (s - s_build)|^2 and |v|^2 = (v_0 v_0 + v_1 v_1) + v_2 v_2 (v after the kick,
// the drift's) among the particles (0 if none).
struct DriftResult {
  double moved2 = 0, speed2 = 0;
};

// Particles [begin, end).
DriftResult drift_scalar(const DriftInput&, std::int64_t begin, std::int64_t end);
DriftResult drift_avx512(const DriftInput&, std::int64_t begin, std::int64_t end);

}  // namespace dem::sweep
