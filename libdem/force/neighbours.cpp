#include "libdem/force/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dem {

namespace {

// A particle further than this many cells from its image (or not finite) did not move there: the
// state diverged, and its image count would overflow.
constexpr double max_cells_away = 1 << 30;

void wrap_positions(Particles& p) {
  for (std::size_t k = 0; k < p.size(); ++k) {
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(p.position[k][a]);
      if (!(std::abs(f) < max_cells_away) ||
          std::abs(static_cast<double>(p.image[k][a]) + f) >= max_cells_away) {
        std::ostringstream msg;
        msg << "particle " << k << ": reduced position s" << a + 1 << " = " << p.position[k][a]
            << " (image " << p.image[k][a] << ") is not a position in or near the cell: the state diverged";
        throw std::runtime_error(msg.str());
      }
      if (f != 0.0) {
        p.position[k][a] -= f;
        if (p.position[k][a] >= 1.0) p.position[k][a] = 0.0;  // -1e-17 - floor = 1.0 in fp
        p.image[k][a] += static_cast<int>(f);
      }
    }
  }
}

}  // namespace

void build_adjacency(PairList& list, std::size_t n_particles) {
  list.adjacency_offset.assign(n_particles + 1, 0);
  for (std::size_t k = 0; k < list.size(); ++k) {
    ++list.adjacency_offset[list.first[k] + 1];
    ++list.adjacency_offset[list.second[k] + 1];
  }
  for (std::size_t i = 0; i < n_particles; ++i) list.adjacency_offset[i + 1] += list.adjacency_offset[i];
  list.adjacency.resize(2 * list.size());
  std::vector<std::int32_t> fill(list.adjacency_offset.begin(), list.adjacency_offset.end() - 1);
  for (std::size_t k = 0; k < list.size(); ++k) {
    list.adjacency[fill[list.first[k]]++] = static_cast<std::int32_t>(2 * k);
    list.adjacency[fill[list.second[k]]++] = static_cast<std::int32_t>(2 * k + 1);
  }
}

PairList build_pairs(Particles& particles, const Cell& cell, double skin) {
  wrap_positions(particles);
  const std::size_t n = particles.size();
  PairList list;
  list.skin = skin;
  list.cell_at_build = cell.H;
  list.position_at_build = particles.position;
  list.max_radius = n ? *std::max_element(particles.radius.begin(), particles.radius.end()) : 0.0;
  const double cutoff = 2.0 * list.max_radius + skin;

  const Vec3 widths = cell.face_widths();
  int bins[3];
  for (int a = 0; a < 3; ++a) {
    bins[a] = static_cast<int>(std::floor(widths[a] / cutoff));
    if (bins[a] < 3) {
      std::ostringstream msg;
      msg << "periodic cell too thin for the neighbour search: face width " << widths[a]
          << " m along cell vector " << a + 1 << " holds fewer than 3 cut-offs of " << cutoff
          << " m (2 x largest radius + skin)";
      throw std::runtime_error(msg.str());
    }
    bins[a] = std::min(bins[a], 1 << 10);
  }
  const std::size_t n_bins = static_cast<std::size_t>(bins[0]) * bins[1] * bins[2];
  auto bin_of = [&](const Vec3& s, int a) {
    return std::clamp(static_cast<int>(s[a] * bins[a]), 0, bins[a] - 1);
  };
  std::vector<Int3> bin(n);
  std::vector<std::int32_t> bin_start(n_bins + 1, 0), members(n);
  auto flat = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * bins[1] + y) * bins[0] + x; };
  for (std::size_t k = 0; k < n; ++k) {
    bin[k] = {bin_of(particles.position[k], 0), bin_of(particles.position[k], 1),
              bin_of(particles.position[k], 2)};
    ++bin_start[flat(bin[k].x(), bin[k].y(), bin[k].z()) + 1];
  }
  for (std::size_t b = 0; b < n_bins; ++b) bin_start[b + 1] += bin_start[b];
  {
    std::vector<std::int32_t> fill(bin_start.begin(), bin_start.end() - 1);
    for (std::size_t k = 0; k < n; ++k)
      members[fill[flat(bin[k].x(), bin[k].y(), bin[k].z())]++] = static_cast<std::int32_t>(k);
  }

  // Block by block (pair_block particles): the pairs touching now, then those only within the
  // skin (neighbours.hpp).
  PairList near;
  auto close_block = [&] {
    list.first.insert(list.first.end(), near.first.begin(), near.first.end());
    list.second.insert(list.second.end(), near.second.begin(), near.second.end());
    list.shift.insert(list.shift.end(), near.shift.begin(), near.shift.end());
    near.first.clear();
    near.second.clear();
    near.shift.clear();
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (i % pair_block == 0) close_block();
    const Vec3& si = particles.position[i];
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int off[3] = {dx, dy, dz};
          int nb[3];
          Int3 shift;
          for (int a = 0; a < 3; ++a) {
            nb[a] = bin[i][a] + off[a];
            shift[a] = nb[a] < 0 ? -1 : (nb[a] >= bins[a] ? 1 : 0);
            nb[a] -= shift[a] * bins[a];
          }
          const std::size_t b = flat(nb[0], nb[1], nb[2]);
          for (std::int32_t m = bin_start[b]; m < bin_start[b + 1]; ++m) {
            const std::size_t j = members[m];
            if (j <= i) continue;
            const Vec3 l = cell.H * (particles.position[j] + shift.cast<double>() - si);
            const double contact = particles.radius[i] + particles.radius[j], reach = contact + skin;
            const double l2 = l.squaredNorm();
            if (l2 < reach * reach) {
              PairList& to = l2 < contact * contact ? list : near;
              to.first.push_back(static_cast<std::int32_t>(i));
              to.second.push_back(static_cast<std::int32_t>(j));
              to.shift.push_back(shift);
            }
          }
        }
  }
  close_block();
  build_adjacency(list, n);
  return list;
}

bool needs_rebuild(const PairList& pairs, const Particles& particles, const Cell& cell) {
  if (pairs.position_at_build.size() != particles.size()) return true;
  double max_disp2 = 0;
  for (std::size_t k = 0; k < particles.size(); ++k)
    max_disp2 = std::max(max_disp2, (cell.H * (particles.position[k] - pairs.position_at_build[k])).squaredNorm());
  return needs_rebuild(pairs, max_disp2, cell);
}

bool needs_rebuild(const PairList& pairs, double max_disp2, const Cell& cell) {
  const double stretch = stretch_since(pairs.cell_at_build, cell.H);
  // A pair outside the list had |l0| > 2 R_max + skin; it can touch only if
  // 2 d_max + stretch (2 R_max + skin) > skin.
  return 2.0 * std::sqrt(max_disp2) + stretch * (2.0 * pairs.max_radius + pairs.skin) > pairs.skin;
}

std::vector<std::array<std::int64_t, 5>> brute_force_pairs(const Particles& particles,
                                                           const Cell& cell, double skin) {
  std::vector<std::array<std::int64_t, 5>> out;
  const std::size_t n = particles.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (int x = -2; x <= 2; ++x)
        for (int y = -2; y <= 2; ++y)
          for (int z = -2; z <= 2; ++z) {
            const Vec3 sj = particles.position[j] + Vec3(x, y, z);
            const Vec3 l = cell.H * (sj - particles.position[i]);
            const double reach = particles.radius[i] + particles.radius[j] + skin;
            if (l.squaredNorm() < reach * reach)
              out.push_back({static_cast<std::int64_t>(i), static_cast<std::int64_t>(j), x, y, z});
          }
  return out;
}

}  // namespace dem
