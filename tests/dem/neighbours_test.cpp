// The cell-list pair search against brute force, in a strongly deformed cell.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>
#include <random>

#include "libdem/force/neighbours.hpp"

using namespace dem;

namespace {

Particles random_particles(std::size_t n, std::uint64_t seed, double R) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1), r(0.8, 1.2);
  Particles p;
  for (std::size_t k = 0; k < n; ++k) {
    // Some outside [0,1): the build must wrap them and count the images.
    p.position.emplace_back(u(rng) * 1.4 - 0.2, u(rng), u(rng) * 1.2 - 0.1);
    p.radius.push_back(R * r(rng));
  }
  p.image.assign(n, Int3::Zero());
  return p;
}

std::vector<std::array<std::int64_t, 5>> as_sorted(const PairList& l) {
  std::vector<std::array<std::int64_t, 5>> v;
  for (std::size_t k = 0; k < l.size(); ++k) {
    std::int64_t i = l.first[k], j = l.second[k];
    Int3 s = l.shift[k];
    if (i > j) std::swap(i, j), s = -s;
    v.push_back({i, j, s.x(), s.y(), s.z()});
  }
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

TEST(Neighbours, CellListMatchesBruteForceInADeformedCell) {
  const double R = 1e-4;
  Particles p = random_particles(600, 3, R);
  Cell cell;
  // Stretched, compressed and sheared in several planes.
  cell.H << 3.0e-3, 0.9e-3, -0.4e-3,
            0.0, 2.4e-3, 0.6e-3,
            0.2e-3, 0.0, 2.8e-3;
  const PairList list = build_pairs(p, cell, 0.3 * R);
  for (const auto& s : p.position)
    for (int a = 0; a < 3; ++a) ASSERT_TRUE(s[a] >= 0.0 && s[a] < 1.0);
  auto brute = brute_force_pairs(p, cell, 0.3 * R);
  std::sort(brute.begin(), brute.end());
  ASSERT_GT(brute.size(), 100u);
  EXPECT_EQ(as_sorted(list), brute);
  // Every particle's adjacency lists exactly its pairs.
  std::size_t total = 0;
  for (std::size_t a = 0; a < p.size(); ++a) total += list.adjacency_offset[a + 1] - list.adjacency_offset[a];
  EXPECT_EQ(total, 2 * list.size());
}

TEST(Neighbours, WrappingCountsImages) {
  Particles p = random_particles(50, 5, 1e-4);
  std::vector<Vec3> unwrapped = p.position;
  Cell cell;
  cell.H = 3e-3 * Mat3::Identity();
  build_pairs(p, cell, 1e-5);
  for (std::size_t k = 0; k < p.size(); ++k)
    EXPECT_NEAR((p.position[k] + p.image[k].cast<double>() - unwrapped[k]).norm(), 0.0, 1e-15);
}

TEST(Neighbours, RebuildCriterionSeesDisplacementAndCellStretch) {
  Particles p = random_particles(200, 7, 1e-4);
  Cell cell;
  cell.H = 3e-3 * Mat3::Identity();
  const double skin = 2e-5;
  PairList list = build_pairs(p, cell, skin);
  EXPECT_FALSE(needs_rebuild(list, p, cell));
  // One particle moves by just under skin/2: still valid; just over: rebuild.
  Particles moved = p;
  moved.position[3].x() += 0.49 * skin / 3e-3;
  EXPECT_FALSE(needs_rebuild(list, moved, cell));
  moved.position[3].x() += 0.02 * skin / 3e-3;
  EXPECT_TRUE(needs_rebuild(list, moved, cell));
  // No particle moves, but the cell shears: the branches stretch.
  Cell sheared = cell;
  sheared.H(0, 1) += 0.5 * skin / (2.0 * list.max_radius + skin) * 3e-3;
  EXPECT_FALSE(needs_rebuild(list, p, sheared));
  sheared.H(0, 1) += 1.0 * skin / (2.0 * list.max_radius + skin) * 3e-3;
  EXPECT_TRUE(needs_rebuild(list, p, sheared));
}

TEST(Neighbours, TooThinACellIsAClearError) {
  Particles p = random_particles(10, 1, 1e-4);
  Cell cell;
  cell.H = 5e-4 * Mat3::Identity();
  try {
    build_pairs(p, cell, 1e-5);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("too thin"), std::string::npos) << e.what();
  }
}

TEST(Neighbours, APositionFarOutsideTheCellIsADivergedStateNotAnImage) {
  Cell cell;
  cell.H = 3e-3 * Mat3::Identity();
  for (const double s : {3e9, -3e9, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    Particles p = random_particles(50, 5, 1e-4);
    p.position[7][1] = s;
    try {
      build_pairs(p, cell, 1e-5);
      FAIL() << s;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("particle 7: reduced position s2"), std::string::npos) << e.what();
    }
  }
  // Near the image limit: an image count that would overflow.
  Particles p = random_particles(50, 5, 1e-4);
  p.image[3][0] = (1 << 30) - 1;
  p.position[3][0] = 2.5;
  EXPECT_THROW(build_pairs(p, cell, 1e-5), std::runtime_error);
}
