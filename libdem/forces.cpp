#include "libdem/forces.hpp"

#include "libdem/reduce.hpp"

#include <algorithm>
#include <cmath>

namespace dem {

namespace {

constexpr std::int64_t gather_chunk = 1024;

void resize_pair_forces(PairForces& pf, std::size_t n) {
  pf.force.resize(n);
  pf.normal.resize(n);
  pf.normal_force.resize(n);
  pf.overlap.resize(n);
  pf.distance.resize(n);
}

// One kernel per scene kind, chosen once: a frictionless scene never touches history or spins.
template <bool Friction>
ForceSummary evaluate_pairs(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                            State& state) {
  const Particles& p = state.particles;
  const PairList& pairs = state.pairs;
  PairForces& out = state.pair_forces;
  ContactHistory& hist = state.history;
  const Mat3& H = state.cell.H;
  // The branch at the start of the increment is l_old = H_old ds_old with
  // ds_old = ds_new - dt H^-1 v_rel, so dl = dH ds_old + dt v_rel exactly.
  const Mat3 dH_Hinv_dt = cell_increment * H.inverse() * dt;
  const std::int64_t n_pairs = static_cast<std::int64_t>(pairs.size());
  double kn_max = 0, kt_max = 0;

#pragma omp parallel for schedule(static) reduction(max : kn_max, kt_max) if (n_pairs > 4 * parallel_threshold)
  for (std::int64_t k = 0; k < n_pairs; ++k) {
    const std::int32_t i = pairs.first[k], j = pairs.second[k];
    const Vec3 ds = p.position[j] + pairs.shift[k].cast<double>() - p.position[i];
    const Vec3 l = H * ds;
    const double r = l.norm();
    const double Ri = p.radius[i], Rj = p.radius[j];
    const double overlap = Ri + Rj - r;
    out.distance[k] = r;
    out.overlap[k] = overlap;
    if (overlap <= 0.0) {
      out.force[k].setZero();
      out.normal[k].setZero();
      out.normal_force[k] = 0.0;
      if constexpr (Friction) {
        hist.tangential_force[k].setZero();
        hist.normal[k].setZero();
        hist.sliding[k] = 0;
      }
      continue;
    }
    const Vec3 n = l / r;
    const double R_eff = HertzMindlin::effective_radius(Ri, Rj);
    const double f_N = law.normal_force(overlap, R_eff);
    kn_max = std::max(kn_max, law.normal_stiffness(overlap, R_eff));
    out.normal[k] = n;
    out.normal_force[k] = f_N;
    Vec3 F = f_N * n;
    if constexpr (Friction) {
      const double K_T = law.tangential_stiffness(overlap, R_eff);
      kt_max = std::max(kt_max, K_T);
      const Vec3 v_rel = p.velocity[j] - p.velocity[i];
      const Vec3 dl = cell_increment * ds - dH_Hinv_dt * v_rel + dt * v_rel;
      const double arm_i = Ri - 0.5 * overlap, arm_j = Rj - 0.5 * overlap;
      const Vec3 spin = arm_i * p.angular_velocity[i] + arm_j * p.angular_velocity[j];
      // Displacement of j's contact point relative to i's over the increment.
      const Vec3 slip = dl - dt * spin.cross(n);
      const double twist = 0.5 * dt * (p.angular_velocity[i] + p.angular_velocity[j]).dot(n);
      TangentialHistory old{hist.tangential_force[k], hist.normal[k], hist.sliding[k] != 0};
      bool sliding = false;
      const Vec3 ft = tangential_update(law, old, n, twist, f_N, K_T, slip, sliding);
      hist.tangential_force[k] = ft;
      hist.normal[k] = n;
      hist.sliding[k] = sliding;
      F += ft;
    }
    out.force[k] = F;
  }
  return {kn_max, kt_max, Mat3::Zero()};
}

// Fixed-order gather: each particle sums its own pairs in adjacency order. The Love–Weber stress
// is summed on the way (each pair once, by its `first` particle) in fixed chunks of particles, so
// it too is bitwise independent of the thread count.
template <bool Friction>
Mat3 gather(State& state) {
  Particles& p = state.particles;
  const PairList& pairs = state.pairs;
  const PairForces& pf = state.pair_forces;
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  constexpr std::int64_t chunk = gather_chunk;
  const std::int64_t n_chunks = (n + chunk - 1) / chunk;
  std::vector<Mat3> partial(static_cast<std::size_t>(n_chunks), Mat3::Zero());
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
  for (std::int64_t c = 0; c < n_chunks; ++c) {
    Mat3 virial = Mat3::Zero();
    const std::int64_t end = std::min(n, (c + 1) * chunk);
    for (std::int64_t a = c * chunk; a < end; ++a) {
      Vec3 f = Vec3::Zero(), t = Vec3::Zero();
      for (std::int32_t e = pairs.adjacency_offset[a]; e < pairs.adjacency_offset[a + 1]; ++e) {
        const std::int32_t k = pairs.adjacency[e] >> 1;
        const bool is_second = pairs.adjacency[e] & 1;
        if (pf.overlap[k] <= 0.0) continue;
        const Vec3& F = pf.force[k];
        if (is_second) {
          f += F;
        } else {
          f -= F;
          virial.noalias() += (pf.distance[k] * F) * pf.normal[k].transpose();
        }
        if constexpr (Friction) {
          // Torque about the centre: contact point at +arm n from `first`, -arm n from
          // `second`; both give -arm n x F.
          const double arm = p.radius[a] - 0.5 * pf.overlap[k];
          t -= arm * pf.normal[k].cross(F);
        }
      }
      p.force[a] = f;
      if constexpr (Friction) p.torque[a] = t;
    }
    partial[static_cast<std::size_t>(c)] = virial;
  }
  Mat3 virial = Mat3::Zero();
  for (const Mat3& v : partial) virial += v;
  return -0.5 * (virial + virial.transpose()) / state.cell.volume();
}

}  // namespace

ForceSummary evaluate_forces(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                             State& state) {
  const std::size_t n_pairs = state.pairs.size();
  resize_pair_forces(state.pair_forces, n_pairs);
  Particles& p = state.particles;
  p.force.resize(p.size());
  const bool friction = law.friction > 0.0;
  if (friction) {
    if (!p.rotates()) p.angular_velocity.assign(p.size(), Vec3::Zero());
    p.torque.resize(p.size());
    if (state.history.tangential_force.size() != n_pairs) {
      state.history.tangential_force.assign(n_pairs, Vec3::Zero());
      state.history.normal.assign(n_pairs, Vec3::Zero());
      state.history.sliding.assign(n_pairs, 0);
    }
    ForceSummary s = evaluate_pairs<true>(law, cell_increment, dt, state);
    s.stress = gather<true>(state);
    return s;
  }
  ForceSummary s = evaluate_pairs<false>(law, cell_increment, dt, state);
  s.stress = gather<false>(state);
  return s;
}

Mat3 contact_stress(const State& state) {
  // The same pairs in the same order as gather(), so a restarted engine sees bitwise the stress
  // the uninterrupted one saw.
  const PairList& pairs = state.pairs;
  const PairForces& pf = state.pair_forces;
  const std::int64_t n = static_cast<std::int64_t>(state.particles.size());
  Mat3 virial = Mat3::Zero();
  if (pf.overlap.size() != pairs.size()) return virial;  // not evaluated yet
  for (std::int64_t c = 0; c * gather_chunk < n; ++c) {
    Mat3 part = Mat3::Zero();
    for (std::int64_t a = c * gather_chunk; a < std::min(n, (c + 1) * gather_chunk); ++a)
      for (std::int32_t e = pairs.adjacency_offset[a]; e < pairs.adjacency_offset[a + 1]; ++e) {
        const std::int32_t k = pairs.adjacency[e] >> 1;
        if ((pairs.adjacency[e] & 1) || pf.overlap[k] <= 0.0) continue;
        part.noalias() += (pf.distance[k] * pf.force[k]) * pf.normal[k].transpose();
      }
    virial += part;
  }
  return -0.5 * (virial + virial.transpose()) / state.cell.volume();
}

State apply_increment(const State& state, const HertzMindlin& law, const std::vector<Vec3>& u,
                      const std::vector<Vec3>& theta, const Mat3& E) {
  State next = state;
  const Mat3 H_new = (Mat3::Identity() + E) * state.cell.H;
  const Mat3 H_new_inv = H_new.inverse();
  next.cell.H = H_new;
  Particles& p = next.particles;
  for (std::size_t a = 0; a < p.size(); ++a) {
    p.position[a] += H_new_inv * u[a];
    p.velocity[a] = u[a];  // motion over the increment with dt = 1
  }
  if (law.friction > 0.0) {
    p.angular_velocity.assign(p.size(), Vec3::Zero());
    for (std::size_t a = 0; a < p.size() && a < theta.size(); ++a) p.angular_velocity[a] = theta[a];
  }
  evaluate_forces(law, H_new - state.cell.H, 1.0, next);
  return next;
}

}  // namespace dem
