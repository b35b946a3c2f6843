#include "libstiff/network/network.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace stiff {

bool ContactNetwork::rotations() const {
  for (double kt : tangential_stiffness)
    if (kt > 0.0) return true;
  return false;
}

Mat3 ContactNetwork::stress() const {
  Mat3 s = Mat3::Zero();
  for (std::size_t c = 0; c < n_contacts(); ++c) s -= contact_force(c) * branch[c].transpose();
  s /= volume();
  return 0.5 * (s + s.transpose());
}

void add_contact(ContactNetwork& net, std::int32_t i, std::int32_t j, const Int3& shift,
                 const ContactSprings& springs) {
  const auto n_p = static_cast<std::int32_t>(net.n_particles());
  if (i < 0 || j < 0 || i >= n_p || j >= n_p || (i == j && shift.isZero())) {
    std::ostringstream msg;
    msg << "contact network: contact " << net.n_contacts() << " joins particles " << i << " and "
        << j << " (shift " << shift.transpose() << "), not two particles of " << n_p;
    throw std::invalid_argument(msg.str());
  }
  const Vec3 l = net.position[j] + net.cell * shift.cast<double>() - net.position[i];
  const double r = l.norm();
  const double overlap = net.radius[i] + net.radius[j] - r;
  const Vec3 n = l / r;
  if (!(overlap > 0.0)) {
    std::ostringstream msg;
    msg << "contact network: contact " << net.n_contacts() << " between particles " << i << " and "
        << j << " has overlap " << overlap << " m (must be > 0)";
    throw std::invalid_argument(msg.str());
  }
  if (std::abs(springs.tangential_force.dot(n)) > 1e-9 * (springs.tangential_force.norm() + springs.normal_force)) {
    std::ostringstream msg;
    msg << "contact network: contact " << net.n_contacts() << " has a tangential force with normal "
        << "component " << springs.tangential_force.dot(n) << " N";
    throw std::invalid_argument(msg.str());
  }
  net.first.push_back(i);
  net.second.push_back(j);
  net.shift.push_back(shift);
  net.branch.push_back(l);
  net.distance.push_back(r);
  net.normal.push_back(n);
  net.overlap.push_back(overlap);
  net.normal_force.push_back(springs.normal_force);
  net.tangential_force.push_back(springs.tangential_force);
  net.normal_stiffness.push_back(springs.normal_stiffness);
  net.tangential_stiffness.push_back(springs.tangential_stiffness);
  net.sliding.push_back(springs.sliding ? 1 : 0);
}

ContactNetwork network_from_state(const dem::State& state, const dem::HertzMindlin& law) {
  dem::expect_pair_forces(state, "network_from_state");
  const dem::Particles& p = state.particles;
  ContactNetwork net;
  net.cell = state.cell.H;
  net.friction = law.friction;
  net.radius = p.radius;
  net.id = p.id;
  net.position.resize(p.size());
  for (std::size_t a = 0; a < p.size(); ++a) net.position[a] = state.cell.H * p.position[a];
  const bool friction = law.friction > 0.0;
  const dem::PairList& pairs = state.pairs;
  // A frictionless state linearised with friction (every contact sticking, the frozen case) has
  // no tangential force to carry: its contacts start with f_T = 0 and the Mindlin K_T.
  const bool history = friction && state.friction > 0.0;
  if (history && state.history.tangential_force.size() != pairs.size()) {
    std::ostringstream msg;
    msg << "contact network: the state has friction " << law.friction << " but tangential history for "
        << state.history.tangential_force.size() << " of " << pairs.size() << " pairs";
    throw std::invalid_argument(msg.str());
  }
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::int32_t i = pairs.first[k], j = pairs.second[k];
    // The branch exactly as libdem's force routine forms it, from reduced coordinates.
    const Vec3 ds = p.position[j] + pairs.shift[k].cast<double>() - p.position[i];
    const Vec3 l = state.cell.H * ds;
    const double r = l.norm();
    const double overlap = dem::contact_overlap<dem::Real>(p.radius[i], p.radius[j], r);
    if (overlap <= 0.0) continue;
    const double R_eff = dem::HertzMindlin::effective_radius(p.radius[i], p.radius[j]);
    net.first.push_back(i);
    net.second.push_back(j);
    net.shift.push_back(pairs.shift[k]);
    net.branch.push_back(l);
    net.distance.push_back(r);
    const Vec3 n = l * (1.0 / r);  // as the force routine forms it (pair_kernel.hpp)
    net.normal.push_back(n);
    net.overlap.push_back(overlap);
    net.normal_force.push_back(law.normal_force(overlap, R_eff));
    net.normal_stiffness.push_back(law.normal_stiffness(overlap, R_eff));
    if (friction) {
      // Carried into the current frame exactly as a zero increment of apply_increment would:
      // the network is then the base point of the residual it linearises.
      const Vec3 n_old = history ? state.history.normal[k] : Vec3::Zero();
      net.tangential_force.push_back(n_old.squaredNorm() > 0
                                         ? dem::carry_tangential(state.history.tangential_force[k], n_old, n, 0.0)
                                         : Vec3::Zero());
      net.tangential_stiffness.push_back(law.tangential_stiffness(overlap, R_eff));
      net.sliding.push_back(history ? state.history.sliding[k] : 0);
    } else {
      net.tangential_force.push_back(Vec3::Zero());
      net.tangential_stiffness.push_back(0.0);
      net.sliding.push_back(0);
    }
  }
  return net;
}

CapCount mark_sliding_at_cap(ContactNetwork& net, double cap_tolerance) {
  if (!(cap_tolerance >= 0.0) || cap_tolerance >= 1.0) {
    std::ostringstream msg;
    msg << "contact network: cap tolerance " << cap_tolerance << " (must be in [0, 1))";
    throw std::invalid_argument(msg.str());
  }
  CapCount count;
  for (std::size_t c = 0; c < net.n_contacts(); ++c) {
    count.flagged += net.sliding[c] != 0;
    const double f_T = net.tangential_force[c].norm();
    if (cap_tolerance > 0.0 && net.tangential_stiffness[c] > 0.0 && f_T > 0.0 &&
        f_T >= (1.0 - cap_tolerance) * net.friction * net.normal_force[c])
      net.sliding[c] = 1;
    count.marked += net.sliding[c] != 0;
  }
  return count;
}

}  // namespace stiff
