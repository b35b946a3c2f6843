#pragma once
// Periodic replicas of a DEM state for the benchmarks (what accuracy costs at larger N):
// n[0] x n[1] x n[2] copies of the cell, every particle, pair, tangential history and force copied,
// so that the replica is the same packing (the same A per volume) with n[0] n[1] n[2] times the
// spheres. Copy (k0, k1, k2) of particle i sits at reduced position (s_i + k) / n of the cell
// H' = H diag(n); pair (i, j, shift) of copy k pairs with j's copy (k + shift) mod n, with shift
// floor((k + shift) / n), so its branch H'((s_j + k_j) / n + shift' - (s_i + k) / n) = H (s_j + shift - s_i)
// is the cell's own.
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "libdem/core/state.hpp"

namespace bench {

template <class T>
void repeat(std::vector<T>& v, std::size_t copies) {
  const std::size_t n = v.size();
  v.reserve(n * copies);
  for (std::size_t c = 1; c < copies; ++c)
    for (std::size_t k = 0; k < n; ++k) v.push_back(v[k]);
}

inline dem::State replicate_state(const dem::State& cell, const std::array<int, 3>& n) {
  if (n[0] < 1 || n[1] < 1 || n[2] < 1) throw std::invalid_argument("replicate: copies must be >= 1 per axis");
  const std::size_t copies = static_cast<std::size_t>(n[0]) * n[1] * n[2];
  const std::size_t np = cell.particles.size(), npairs = cell.pairs.size();
  dem::State s = cell;
  const Eigen::Vector3d nv(n[0], n[1], n[2]);
  s.cell.H = cell.cell.H * nv.asDiagonal();
  s.reference_cell = cell.reference_cell * nv.asDiagonal();
  auto index_of = [&](int a, int b, int c) { return static_cast<std::size_t>((a * n[1] + b) * n[2] + c); };

  dem::Particles& p = s.particles;
  for (auto* v : {&p.position, &p.velocity, &p.angular_velocity, &p.force, &p.torque}) repeat(*v, copies);
  for (auto* v : {&p.radius, &p.mass, &p.inertia}) repeat(*v, copies);
  repeat(p.image, copies);
  p.id.resize(np * copies);
  std::vector<dem::Vec3> at_build = cell.pairs.position_at_build;
  repeat(at_build, copies);
  for (int a = 0; a < n[0]; ++a)
    for (int b = 0; b < n[1]; ++b)
      for (int c = 0; c < n[2]; ++c) {
        const std::size_t k = index_of(a, b, c);
        const dem::Vec3 offset(a, b, c);
        for (std::size_t i = 0; i < np; ++i) {
          const std::size_t q = k * np + i;
          p.position[q] = (cell.particles.position[i] + offset).cwiseQuotient(nv);
          p.image[q] = dem::Int3::Zero();
          p.id[q] = static_cast<std::int64_t>(q);
          if (!at_build.empty()) at_build[q] = (cell.pairs.position_at_build[i] + offset).cwiseQuotient(nv);
        }
      }

  dem::PairList& pl = s.pairs;
  pl.first.clear(), pl.second.clear(), pl.shift.clear();
  for (int a = 0; a < n[0]; ++a)
    for (int b = 0; b < n[1]; ++b)
      for (int c = 0; c < n[2]; ++c) {
        const int k[3] = {a, b, c};
        for (std::size_t m = 0; m < npairs; ++m) {
          const dem::Int3& sh = cell.pairs.shift[m];
          int kj[3];
          dem::Int3 shift;
          for (int d = 0; d < 3; ++d) {
            const int t = k[d] + sh[d];
            shift[d] = static_cast<int>(std::floor(static_cast<double>(t) / n[d]));
            kj[d] = t - shift[d] * n[d];
          }
          pl.first.push_back(static_cast<std::int32_t>(index_of(a, b, c) * np + cell.pairs.first[m]));
          pl.second.push_back(static_cast<std::int32_t>(index_of(kj[0], kj[1], kj[2]) * np + cell.pairs.second[m]));
          pl.shift.push_back(shift);
        }
      }
  pl.position_at_build = at_build;
  pl.cell_at_build = cell.pairs.cell_at_build * nv.asDiagonal();
  pl.adjacency_offset.assign(np * copies + 1, 0);  // rebuilt below, in the engine's order
  for (std::size_t m = 0; m < pl.size(); ++m) ++pl.adjacency_offset[pl.first[m] + 1], ++pl.adjacency_offset[pl.second[m] + 1];
  for (std::size_t i = 0; i < np * copies; ++i) pl.adjacency_offset[i + 1] += pl.adjacency_offset[i];
  pl.adjacency.resize(2 * pl.size());
  std::vector<std::int32_t> fill(pl.adjacency_offset.begin(), pl.adjacency_offset.end() - 1);
  for (std::size_t m = 0; m < pl.size(); ++m) {
    pl.adjacency[fill[pl.first[m]]++] = static_cast<std::int32_t>(2 * m);
    pl.adjacency[fill[pl.second[m]]++] = static_cast<std::int32_t>(2 * m + 1);
  }

  dem::ContactHistory& h = s.history;
  repeat(h.tangential_force, copies), repeat(h.normal, copies), repeat(h.sliding, copies);
  dem::PairForces& f = s.pair_forces;
  repeat(f.force, copies), repeat(f.normal, copies), repeat(f.normal_force, copies), repeat(f.overlap, copies),
      repeat(f.distance, copies);
  return s;
}

}  // namespace bench
