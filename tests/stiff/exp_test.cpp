#include <gtest/gtest.h>
#include <cstdio>
#include "libdem/io/checkpoint.hpp"
namespace {
TEST(Exp, WriteSelf) {
  dem::Checkpoint c = dem::read_checkpoint("/work/baseline/runs/quick/star-0.h5");
  auto& s = c.state;
  const int a = s.pairs.first[0];
  s.pairs.second[0] = a;
  s.pairs.shift[0] = dem::Int3(1, 0, 0);
  const double w = s.cell.H.col(0).norm();
  s.particles.radius[a] = 0.5 * w * 1.0005;
  std::printf("particle %d radius %.3e cell %.3e\n", a, s.particles.radius[a], w);
  // rebuild adjacency? keep
  dem::write_checkpoint("/tmp/ans_exp/self.h5", s, c.observables, c.meta);
}
}
