#pragma once
// Small fixed-size linear algebra used everywhere (Eigen's fixed-size types inline fully).
#include <Eigen/Dense>

namespace dem {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Int3 = Eigen::Vector3i;

// [a]x b = a x b
inline Mat3 cross_matrix(const Vec3& a) {
  Mat3 m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}
}  // namespace dem
