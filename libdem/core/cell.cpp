#include "libdem/core/cell.hpp"

namespace dem {

Vec3 Cell::face_widths() const {
  const double V = std::abs(volume());
  const Vec3 a = H.col(0), b = H.col(1), c = H.col(2);
  return {V / b.cross(c).norm(), V / c.cross(a).norm(), V / a.cross(b).norm()};
}

double stretch_since(const Mat3& H_build, const Mat3& H_now) {
  const Mat3 D = H_now * H_build.inverse() - Mat3::Identity();
  // Frobenius norm bounds the spectral norm; cheap and safe.
  return D.norm();
}

}  // namespace dem
