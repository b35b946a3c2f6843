#include "libdem/engine/observables.hpp"

#include <cmath>
#include <numbers>

namespace dem {

namespace {
Mat3 sym(const Mat3& m) { return 0.5 * (m + m.transpose()); }
// The paper's deviator, with the lateral stress taken as the mean of the two lateral axes.
double deviator(const Mat3& t) { return -(t(2, 2) - 0.5 * (t(0, 0) + t(1, 1))) / 2.0; }
bool touching(const PairForces& pf, std::size_t k) { return pf.overlap[k] > 0.0; }
}  // namespace

std::vector<std::uint8_t> find_rattlers(const State& state, int min_contacts) {
  expect_pair_forces(state, "find_rattlers");
  const std::size_t n = state.particles.size();
  const PairList& pairs = state.pairs;
  const PairForces& pf = state.pair_forces;
  std::vector<int> count(n, 0);
  for (std::size_t k = 0; k < pf.overlap.size(); ++k)
    if (touching(pf, k)) ++count[pairs.first[k]], ++count[pairs.second[k]];
  std::vector<std::uint8_t> rattler(n, 0);
  std::vector<std::int32_t> queue;
  for (std::size_t a = 0; a < n; ++a)
    if (count[a] < min_contacts) rattler[a] = 1, queue.push_back(static_cast<std::int32_t>(a));
  // Removing a rattler takes its contacts away from its neighbours, which may make them rattlers.
  while (!queue.empty()) {
    const std::int32_t a = queue.back();
    queue.pop_back();
    for (std::int32_t e = pairs.adjacency_offset[a]; e < pairs.adjacency_offset[a + 1]; ++e) {
      const std::int32_t k = pairs.adjacency[e] >> 1;
      if (!touching(pf, k)) continue;
      const std::int32_t b = (pairs.adjacency[e] & 1) ? pairs.first[k] : pairs.second[k];
      if (rattler[b]) continue;
      if (--count[b] < min_contacts) rattler[b] = 1, queue.push_back(b);
    }
  }
  return rattler;
}

int rattler_min_contacts(const State& state) { return state.friction > 0 ? 2 : 4; }

Observables measure(const State& state) {
  expect_pair_forces(state, "measure");
  Observables o;
  o.step = state.step;
  o.time = state.time;
  const Particles& p = state.particles;
  const PairForces& pf = state.pair_forces;
  const double V = state.cell.volume();
  const std::size_t n = p.size();

  Mat3 sn = Mat3::Zero(), st = Mat3::Zero(), fabric = Mat3::Zero();
  double sum_contact_force = 0, elastic = 0;
  std::int64_t n_sliding = 0;
  for (std::size_t k = 0; k < pf.overlap.size(); ++k) {
    if (!touching(pf, k)) continue;
    ++o.n_contacts;
    const Vec3& nrm = pf.normal[k];
    const Vec3 ft = pf.force[k] - pf.normal_force[k] * nrm;
    sn += (pf.normal_force[k] * pf.distance[k]) * nrm * nrm.transpose();
    st += pf.distance[k] * ft * nrm.transpose();
    fabric += nrm * nrm.transpose();
    sum_contact_force += pf.force[k].norm();
    elastic += 0.4 * pf.normal_force[k] * pf.overlap[k];  // integral of f_N ~ delta^(3/2)
    if (!state.history.empty() && state.history.sliding[k]) ++n_sliding;
  }
  o.stress_normal = -sn / V;
  o.stress_tangential = -sym(st) / V;
  o.stress = o.stress_normal + o.stress_tangential;
  o.pressure = -o.stress.trace() / 3.0;
  o.q = deviator(o.stress);
  o.q_normal = deviator(o.stress_normal);
  o.q_tangential = deviator(o.stress_tangential);
  o.strain = state.strain;
  o.volume_strain = -state.strain.trace();
  o.shear_strain = deviator(state.strain);
  if (o.n_contacts > 0) {
    o.fabric = fabric / static_cast<double>(o.n_contacts);
    o.sliding_fraction = static_cast<double>(n_sliding) / static_cast<double>(o.n_contacts);
  }

  double solid = 0, kinetic = 0, sum_net_force = 0;
  for (std::size_t a = 0; a < n; ++a) {
    solid += 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[a], 3);
    kinetic += 0.5 * p.mass[a] * p.velocity[a].squaredNorm();
    if (p.rotates()) kinetic += 0.5 * p.inertia[a] * p.angular_velocity[a].squaredNorm();
    if (!p.force.empty()) sum_net_force += p.force[a].norm();
  }
  o.solid_fraction = solid / V;
  o.kinetic_energy = kinetic;
  o.elastic_energy = elastic;
  if (n > 0 && o.pressure > 0) {
    double mass = 0, diameter = 0;
    for (std::size_t a = 0; a < n; ++a) mass += p.mass[a], diameter += 2.0 * p.radius[a];
    const double density = mass / solid, rate = state.servo.strain_rate.diagonal().cwiseAbs().maxCoeff();
    o.inertial_number = rate * diameter / static_cast<double>(n) * std::sqrt(density / o.pressure);
  }
  if (n > 0) o.coordination = 2.0 * static_cast<double>(o.n_contacts) / static_cast<double>(n);
  if (o.n_contacts > 0 && n > 0)
    o.unbalanced_force_ratio = (sum_net_force / n) / (sum_contact_force / o.n_contacts);

  if (!pf.overlap.empty()) {
    const auto rattler = find_rattlers(state, rattler_min_contacts(state));
    std::int64_t kept_contacts = 0;
    for (std::size_t k = 0; k < pf.overlap.size(); ++k)
      if (touching(pf, k) && !rattler[state.pairs.first[k]] && !rattler[state.pairs.second[k]])
        ++kept_contacts;
    for (auto r : rattler) o.n_rattlers += r;
    const std::int64_t kept = static_cast<std::int64_t>(n) - o.n_rattlers;
    if (kept > 0) o.coordination_no_rattlers = 2.0 * static_cast<double>(kept_contacts) / kept;
  }
  return o;
}

double overlap_volume_strain(const State& state) {
  expect_pair_forces(state, "overlap_volume_strain");
  const PairForces& pf = state.pair_forces;
  double overlap = 0, diameter = 0;
  std::int64_t n = 0;
  for (std::size_t k = 0; k < pf.overlap.size(); ++k) {
    if (!touching(pf, k)) continue;
    overlap += pf.overlap[k];
    diameter += state.particles.radius[state.pairs.first[k]] + state.particles.radius[state.pairs.second[k]];
    ++n;
  }
  return n ? 3.0 * overlap / diameter : 0.0;
}

}  // namespace dem
