// The tensor step: A = S_E - S_q X from the solved strain columns (d sigma = S_E eps + S_q q with
// q = -X eps), and the state of the network the tangent is taken at (its stress and balance).
#include <algorithm>
#include <cmath>

#include "libstiff/solve/steps.hpp"
#include "libstiff/solve/stopwatch.hpp"
#include "libstiff/tensor/tensor.hpp"

namespace stiff {

void take_tangent(const ColumnsSolved& solved, const DofMap& dofs, StaticSolveResult& R) {
  R.A_affine = solved.assembly.stress_strain;
  const auto t0 = Clock::now();
  R.A = solved.assembly.stress_strain - solved.assembly.stress_dofs * solved.X;
  R.timings.tensor += seconds_since(t0);
  R.dofs = dofs;
  R.fluctuations = -solved.X;
}

Eigen::Matrix<double, 6, 1> tangent_column(const Assembly& assembly, const Eigen::MatrixXd& X, int m) {
  return assembly.stress_strain.col(m) - assembly.stress_dofs * X.col(m);
}

void network_stress(const ContactNetwork& net, const RattlerRemoval& rattlers, StaticSolveResult& R) {
  const double V = net.volume();
  std::vector<Vec3> net_force(net.n_particles(), Vec3::Zero());
  Mat3 stress = Mat3::Zero();
  double sum_contact = 0;
  R.min_normal_stiffness = INFINITY;
  for (std::size_t c = 0; c < net.n_contacts(); ++c) {
    if (!rattlers.active_contact[c]) continue;
    const Vec3 F = net.contact_force(c);
    stress -= F * net.branch[c].transpose() / V;
    net_force[net.second[c]] += F;
    net_force[net.first[c]] -= F;
    sum_contact += F.norm();
    R.min_normal_stiffness = std::min(R.min_normal_stiffness, net.normal_stiffness[c]);
    R.max_normal_stiffness = std::max(R.max_normal_stiffness, net.normal_stiffness[c]);
  }
  // A contact carrying a tangential force adds a non-symmetric term, and the sum is symmetric only
  // where every particle's moments balance: the stress reported is its symmetric part, formed from
  // a separate sum (in place, Eigen would read entries it has already overwritten).
  R.stress = 0.5 * (stress + stress.transpose());
  R.pressure = -R.stress.trace() / 3.0;
  double sum_net = 0;
  std::size_t n_active = 0;
  for (std::size_t p = 0; p < net.n_particles(); ++p)
    if (rattlers.active_particle[p]) sum_net += net_force[p].norm(), ++n_active;
  if (sum_contact > 0 && n_active > 0)
    R.unbalanced_force_ratio = (sum_net / n_active) / (sum_contact / R.n_active_contacts);
  R.bulk_reuss = reuss_bulk_bound(net, rattlers.active_contact);
}

}  // namespace stiff
