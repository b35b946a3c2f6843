// The drift on doubles, one particle at a time (drift.hpp gives the operations): the fallback
// without AVX-512 and the particles left over after the wide version's groups of eight.
#include "libdem/engine/drift.hpp"

namespace dem::sweep {

DriftResult drift_scalar(const DriftInput& in, std::int64_t begin, std::int64_t end) {
  double largest = 0.0, fastest = 0.0;
  const double* Hi = in.H_inv;
  const double* H = in.H;
  for (std::int64_t a = begin; a < end; ++a) {
    double* v = in.velocity + 3 * a;
    double* s = in.position + 3 * a;
    const double* f = in.force + 3 * a;
    const double kv = in.kick_factor[2 * a];
    for (int c = 0; c < 3; ++c) v[c] = v[c] + kv * f[c];
    double* w = in.angular_velocity ? in.angular_velocity + 3 * a : nullptr;
    if (w) {
      const double* t = in.torque + 3 * a;
      const double kw = in.kick_factor[2 * a + 1];
      for (int c = 0; c < 3; ++c) w[c] = w[c] + kw * t[c];
    }
    const double speed2 = (v[0] * v[0] + v[1] * v[1]) + v[2] * v[2];
    fastest = fastest < speed2 ? speed2 : fastest;
    double u[3];
    for (int r = 0; r < 3; ++r) u[r] = (Hi[3 * r] * v[0] + Hi[3 * r + 1] * v[1]) + Hi[3 * r + 2] * v[2];
    for (int r = 0; r < 3; ++r) s[r] = s[r] + in.dt * u[r];
    const double* s0 = in.position_at_build + 3 * a;
    const double d[3] = {s[0] - s0[0], s[1] - s0[1], s[2] - s0[2]};
    double e[3];
    for (int r = 0; r < 3; ++r) e[r] = (H[3 * r] * d[0] + H[3 * r + 1] * d[1]) + H[3 * r + 2] * d[2];
    const double moved = (e[0] * e[0] + e[1] * e[1]) + e[2] * e[2];
    largest = largest < moved ? moved : largest;  // a NaN leaves it, as std::max(largest, moved)
    double* g = in.grain + static_cast<std::int64_t>(in.grain_stride) * a;
    for (int c = 0; c < 3; ++c) g[c] = s[c];
    g[3] = in.radius[a];
    if (in.grain_stride == 16) {
      for (int c = 0; c < 3; ++c) g[4 + c] = v[c], g[8 + c] = w[c];
      g[7] = 0.0;
      for (int c = 11; c < 16; ++c) g[c] = 0.0;
    }
  }
  return {largest, fastest};
}

}  // namespace dem::sweep
