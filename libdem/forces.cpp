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

// What the kernel needs of one increment, computed once per evaluation. Held by value: each
// thread takes its own copy, which no store through the pair arrays can alias.
struct Increment {
  HertzMindlin law;
  Mat3 H;                // cell at the end of the increment
  Mat3 cell_increment;   // dH = H_end - H_start
  Mat3 dH_Hinv_dt;       // dH H^-1 dt (see pair_force)
  double dt;
};

// Raw views of the arrays one sweep reads and writes, taken once per pass. Through the
// std::vectors of State the compiler would reload every data pointer after each store of a
// sliding flag (a byte store may alias anything), several loads per array per pair.
struct PairArrays {
  const std::int32_t* first;
  const std::int32_t* second;
  const Int3* shift;
  const Vec3* position;
  const Vec3* velocity;
  const Vec3* angular_velocity;  // friction only
  const double* radius;
  Vec3* force;                   // state.pair_forces
  Vec3* normal;
  double* normal_force;
  double* overlap;
  double* distance;
  Vec3* tangential_force;        // state.history (friction only)
  Vec3* history_normal;
  std::uint8_t* sliding;

  static PairArrays of(State& s) {
    Particles& p = s.particles;
    PairForces& f = s.pair_forces;
    ContactHistory& h = s.history;
    return {s.pairs.first.data(),  s.pairs.second.data(),   s.pairs.shift.data(),
            p.position.data(),     p.velocity.data(),       p.angular_velocity.data(),
            p.radius.data(),       f.force.data(),          f.normal.data(),
            f.normal_force.data(), f.overlap.data(),        f.distance.data(),
            h.tangential_force.data(), h.normal.data(),     h.sliding.data()};
  }
};

// The pair's force and what the sweep needs of it beyond the stored arrays.
struct PairOutcome {
  Vec3 force;                // F on `second` (-F on `first`)
  Vec3 moment;               // n x F (friction only; zero if not touching)
  Vec3 normal;               // n
  double distance;           // |l|
  double normal_stiffness;   // K_N (time step)
  double tangential_stiffness;
  bool touching;
};

// One pair over the increment: the contact law, the pair's slot of state.pair_forces and (with
// friction) of state.history. The arithmetic is that of the contact law, term by term, so the
// pair forces do not depend on how the pairs are swept.
template <bool Friction, bool CellMoves>
inline PairOutcome pair_force(const Increment& inc, std::int64_t k, const PairArrays& a) {
  const std::int32_t i = a.first[k], j = a.second[k];
  const Vec3 ds = a.position[j] + a.shift[k].cast<double>() - a.position[i];
  const Vec3 l = inc.H * ds;
  const double r = l.norm();
  const double Ri = a.radius[i], Rj = a.radius[j];
  const double overlap = Ri + Rj - r;
  a.distance[k] = r;
  a.overlap[k] = overlap;
  if (overlap <= 0.0) {
    a.force[k].setZero();
    a.normal[k].setZero();
    a.normal_force[k] = 0.0;
    if constexpr (Friction) {
      a.tangential_force[k].setZero();
      a.history_normal[k].setZero();
      a.sliding[k] = 0;
    }
    return {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), r, 0.0, 0.0, false};
  }
  const Vec3 n = l / r;
  const double R_eff = HertzMindlin::effective_radius(Ri, Rj);
  const double f_N = inc.law.normal_force(overlap, R_eff);
  const double K_N = inc.law.normal_stiffness(overlap, R_eff);
  double K_T = 0;
  a.normal[k] = n;
  a.normal_force[k] = f_N;
  Vec3 F = f_N * n;
  if constexpr (Friction) {
    K_T = inc.law.tangential_stiffness(overlap, R_eff);
    const Vec3 v_rel = a.velocity[j] - a.velocity[i];
    // The branch at the start of the increment is l_old = H_old ds_old with
    // ds_old = ds_new - dt H^-1 v_rel, so dl = dH ds_old + dt v_rel exactly. A cell held still
    // (dH exactly zero) adds nothing but the signs of exact zeros: skip the two products.
    Vec3 dl;
    if constexpr (CellMoves) dl = inc.cell_increment * ds - inc.dH_Hinv_dt * v_rel + inc.dt * v_rel;
    else dl = inc.dt * v_rel;
    const double arm_i = Ri - 0.5 * overlap, arm_j = Rj - 0.5 * overlap;
    const Vec3& w_i = a.angular_velocity[i];
    const Vec3& w_j = a.angular_velocity[j];
    const Vec3 spin = arm_i * w_i + arm_j * w_j;
    // Displacement of j's contact point relative to i's over the increment.
    const Vec3 slip = dl - inc.dt * spin.cross(n);
    const double twist = 0.5 * inc.dt * (w_i + w_j).dot(n);
    const TangentialHistory old{a.tangential_force[k], a.history_normal[k], a.sliding[k] != 0};
    bool sliding = false;
    const Vec3 ft = tangential_update(inc.law, old, n, twist, f_N, K_T, slip, sliding);
    a.tangential_force[k] = ft;
    a.history_normal[k] = n;
    a.sliding[k] = sliding;
    F += ft;
  }
  a.force[k] = F;
  return {F, Friction ? Vec3(n.cross(F)) : Vec3::Zero(), n, r, K_N, K_T, true};
}

// Pass 1, over particles: each pair is evaluated once, by its `first` particle, and the
// Love–Weber virial is summed on the way (each pair once, by its `first`, in adjacency order, in
// fixed chunks of particles: bitwise independent of the thread count, and the order
// contact_stress() uses). With pairs grouped by `first` (build_pairs emits them so) the sweep
// reads and writes the pair arrays in order.
template <bool Friction, bool CellMoves>
ForceSummary pair_pass(const Increment& shared_inc, State& state, std::vector<Vec3>& moments) {
  const PairArrays arrays = PairArrays::of(state);
  const std::int32_t* adjacency_offset = state.pairs.adjacency_offset.data();
  const std::int32_t* adjacency = state.pairs.adjacency.data();
  Vec3* moment = moments.data();
  const std::int64_t n = static_cast<std::int64_t>(state.particles.size());
  constexpr std::int64_t chunk = gather_chunk;
  const std::int64_t n_chunks = (n + chunk - 1) / chunk;
  std::vector<Mat3> partial(static_cast<std::size_t>(n_chunks), Mat3::Zero());
  double kn_max = 0, kt_max = 0;
#pragma omp parallel reduction(max : kn_max, kt_max) if (n > parallel_threshold)
  {
    const Increment inc = shared_inc;
    const PairArrays a = arrays;
#pragma omp for schedule(static)
    for (std::int64_t c = 0; c < n_chunks; ++c) {
      Mat3 virial = Mat3::Zero();
      const std::int64_t end = std::min(n, (c + 1) * chunk);
      for (std::int64_t i = c * chunk; i < end; ++i)
        for (std::int32_t e = adjacency_offset[i]; e < adjacency_offset[i + 1]; ++e) {
          if (adjacency[e] & 1) continue;  // `i` is second: evaluated by the pair's first
          const std::int32_t k = adjacency[e] >> 1;
          const PairOutcome o = pair_force<Friction, CellMoves>(inc, k, a);
          if constexpr (Friction) moment[k] = o.moment;
          if (!o.touching) continue;
          kn_max = std::max(kn_max, o.normal_stiffness);
          kt_max = std::max(kt_max, o.tangential_stiffness);
          virial.noalias() += (o.distance * o.force) * o.normal.transpose();
        }
      partial[static_cast<std::size_t>(c)] = virial;
    }
  }
  Mat3 virial = Mat3::Zero();
  for (const Mat3& v : partial) virial += v;
  return {kn_max, kt_max, -0.5 * (virial + virial.transpose()) / state.cell.volume()};
}

// Pass 2, fixed-order gather: each particle sums its own pairs in adjacency order, so bitwise
// the same for any thread count. Pairs not touching contribute exact zeros (F and n x F are
// zero), which leave the sums bitwise unchanged: no branch on the overlap is needed.
template <bool Friction>
void gather(State& state, const std::vector<Vec3>& moments) {
  const std::int32_t* adjacency_offset = state.pairs.adjacency_offset.data();
  const std::int32_t* adjacency = state.pairs.adjacency.data();
  const Vec3* pair_force = state.pair_forces.force.data();
  const double* overlap = state.pair_forces.overlap.data();
  const Vec3* moment = moments.data();
  const double* radius = state.particles.radius.data();
  Vec3* particle_force = state.particles.force.data();
  Vec3* particle_torque = state.particles.torque.data();
  const std::int64_t n = static_cast<std::int64_t>(state.particles.size());
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
  for (std::int64_t i = 0; i < n; ++i) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (std::int32_t e = adjacency_offset[i]; e < adjacency_offset[i + 1]; ++e) {
      const std::int32_t k = adjacency[e] >> 1;
      // F acts on `second`, -F on `first` (f + (-F) is bitwise f - F).
      const double sign = (adjacency[e] & 1) ? 1.0 : -1.0;
      f += sign * pair_force[k];
      if constexpr (Friction) {
        // Torque about the centre: contact point at +arm n from `first`, -arm n from
        // `second`; both give -arm n x F.
        const double arm = radius[i] - 0.5 * overlap[k];
        t -= arm * moment[k];
      }
    }
    particle_force[i] = f;
    if constexpr (Friction) particle_torque[i] = t;
  }
}

// One kernel per scene kind, chosen once: a frictionless scene never touches history or spins.
template <bool Friction>
ForceSummary evaluate(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                      State& state, ForceWorkspace& workspace) {
  const Increment inc{law, state.cell.H, cell_increment, cell_increment * state.cell.H.inverse() * dt, dt};
  // Every slot is written by pass 1 before pass 2 reads it: no need to clear.
  if constexpr (Friction) workspace.moment.resize(state.pairs.size());
  // Without friction the cell's motion does not enter (no tangential slip): one kernel.
  const bool cell_moves = Friction && cell_increment != Mat3::Zero();
  const ForceSummary s =
      cell_moves ? pair_pass<Friction, true>(inc, state, workspace.moment)
                 : pair_pass<Friction, false>(inc, state, workspace.moment);
  gather<Friction>(state, workspace.moment);
  return s;
}

}  // namespace

ForceSummary evaluate_forces(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                             State& state) {
  ForceWorkspace workspace;
  return evaluate_forces(law, cell_increment, dt, state, workspace);
}

ForceSummary evaluate_forces(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                             State& state, ForceWorkspace& workspace) {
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
    return evaluate<true>(law, cell_increment, dt, state, workspace);
  }
  return evaluate<false>(law, cell_increment, dt, state, workspace);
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
