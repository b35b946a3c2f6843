#include "libstiff/solve/prepared_system.hpp"

namespace stiff {

RigidBlocks rigid_blocks(const ContactNetwork& net, const DofMap& dofs, double length) {
  RigidBlocks rb;
  rb.blocked_index.assign(static_cast<std::size_t>(dofs.size), -1);
  std::vector<std::size_t> particles;
  for (std::size_t p = 0; p < dofs.translation.size(); ++p) {
    if (dofs.translation[p] < 0 && dofs.rotation[p] < 0) continue;
    const int first = 6 * static_cast<int>(particles.size());
    particles.push_back(p);
    for (int a = 0; a < 3; ++a) {
      if (dofs.translation[p] >= 0) rb.blocked_index[static_cast<std::size_t>(dofs.translation[p] + a)] = first + a;
      else rb.padded.push_back(first + a);
      if (dofs.rotation[p] >= 0) rb.blocked_index[static_cast<std::size_t>(dofs.rotation[p] + a)] = first + 3 + a;
      else rb.padded.push_back(first + 3 + a);
    }
  }
  rb.blocked_size = 6 * static_cast<int>(particles.size());
  // Rigid motions about the packing's centre (better conditioned than about the origin).
  Vec3 centre = Vec3::Zero();
  for (std::size_t p : particles) centre += net.position[p];
  if (!particles.empty()) centre /= static_cast<double>(particles.size());
  rb.near_null = Eigen::MatrixXd::Zero(rb.blocked_size, 6);
  for (std::size_t b = 0; b < particles.size(); ++b) {
    const Vec3 r = net.position[particles[b]] - centre;
    for (int v = 0; v < 6; ++v) {
      Vec3 u = Vec3::Zero(), w = Vec3::Zero();
      if (v < 3) u[v] = 1;
      else w[v - 3] = 1, u = w.cross(r);
      for (int a = 0; a < 3; ++a) {
        rb.near_null(static_cast<Eigen::Index>(6 * b + a), v) = u[a];
        rb.near_null(static_cast<Eigen::Index>(6 * b + 3 + a), v) = length * w[a];
      }
    }
  }
  for (int r : rb.padded) rb.near_null.row(r).setZero();
  return rb;
}

}  // namespace stiff
