#pragma once
// A periodic cell that deforms homogeneously. Positions are stored in reduced (fractional)
// coordinates s, x = H s, so the affine part of the motion is carried by the cell matrix H and
// the particles' own displacements are pure fluctuations.
#include "libdem/core/vec.hpp"

namespace dem {

struct Cell {
  Mat3 H = Mat3::Identity();  // columns are the cell vectors, metres

  double volume() const { return H.determinant(); }
  Vec3 to_cartesian(const Vec3& s) const { return H * s; }
  // Distance between opposite faces along each cell vector: what a cell list may assume.
  Vec3 face_widths() const;
};

// Spectral norm bound of (H_now H_build^-1 - I): how much any vector has stretched since a build.
double stretch_since(const Mat3& H_build, const Mat3& H_now);

}  // namespace dem
