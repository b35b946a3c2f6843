#include "libdem/engine/engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "libdem/engine/drift.hpp"
#include "libdem/force/forces.hpp"
#include "libdem/parallel/reduce.hpp"
#include "libdem/parallel/team.hpp"

namespace dem {

namespace {

std::uint64_t pair_key(std::int32_t i, std::int32_t j) {
  const auto a = static_cast<std::uint64_t>(std::min(i, j)), b = static_cast<std::uint64_t>(std::max(i, j));
  return (a << 32) | b;
}

// Moves the tangential history of touching pairs from the old list to the new one (matched by
// particle pair; the cell is at least three cut-offs wide, so a pair has one image in range).
ContactHistory transfer_history(const PairList& old_pairs, const ContactHistory& old_history,
                                const PairList& new_pairs) {
  std::vector<std::pair<std::uint64_t, std::size_t>> old_keys;
  for (std::size_t k = 0; k < old_pairs.size(); ++k)
    if (old_history.normal[k].squaredNorm() > 0)
      old_keys.emplace_back(pair_key(old_pairs.first[k], old_pairs.second[k]), k);
  std::sort(old_keys.begin(), old_keys.end());
  ContactHistory h;
  const std::size_t n = new_pairs.size();
  h.tangential_force.assign(n, Vec3::Zero());
  h.normal.assign(n, Vec3::Zero());
  h.sliding.assign(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t key = pair_key(new_pairs.first[k], new_pairs.second[k]);
    auto it = std::lower_bound(old_keys.begin(), old_keys.end(), std::make_pair(key, std::size_t{0}));
    if (it != old_keys.end() && it->first == key) {
      h.tangential_force[k] = old_history.tangential_force[it->second];
      h.normal[k] = old_history.normal[it->second];
      h.sliding[k] = old_history.sliding[it->second];
    }
  }
  return h;
}

}  // namespace


Engine::Engine(EngineSettings settings, State state)
    : settings_(settings), state_(std::move(state)) {
  law_ = HertzMindlin::of(settings_.material, state_.friction);
  const auto& p = state_.particles;
  min_mass_ = p.size() ? *std::min_element(p.mass.begin(), p.mass.end()) : 1.0;
  min_radius_ = p.size() ? *std::min_element(p.radius.begin(), p.radius.end()) : 1.0;
  if (state_.pairs.position_at_build.size() != p.size()) {
    rebuild_pairs();
    state_.pair_forces = PairForces{};  // they were the old list's: not evaluated for this one
  } else if (state_.pairs.adjacency_offset.size() != p.size() + 1) {
    build_adjacency(state_.pairs, p.size());  // optional in a state: it follows from the pairs
  }
  stress_ = contact_stress(state_);
}

const State& Engine::state() const {
  if (pair_forces_deferred_) {
    // Only the derived pair_forces change: the state's content is what it was (logically const).
    fill_pair_forces(law_, const_cast<State&>(state_), workspace_);
    pair_forces_deferred_ = false;
  }
  return state_;
}

State& Engine::mutable_state() {
  state();
  kick_factors_.clear();  // the caller may change masses
  workspace_.forget_pairs();  // and move particles or change the pair list
  return state_;
}

void Engine::rebuild_pairs() {
  workspace_.grain_outdated();  // the build wraps positions into the cell
  workspace_.forget_pairs();    // and lists other pairs
  PairList fresh = build_pairs(state_.particles, state_.cell, settings_.skin);
  if (!state_.history.empty()) state_.history = transfer_history(state_.pairs, state_.history, fresh);
  state_.pairs = std::move(fresh);
  ++rebuilds_;
}

void Engine::set_friction(double mu) {
  state();  // deferred pair forces belong to the old law
  workspace_.forget_pairs();
  kick_factors_.clear();  // spins may come or go
  state_.friction = mu;
  law_ = HertzMindlin::of(settings_.material, mu);
  if (mu > 0 && !state_.particles.rotates()) {
    state_.particles.angular_velocity.assign(state_.particles.size(), Vec3::Zero());
    state_.particles.torque.assign(state_.particles.size(), Vec3::Zero());
  }
  if (mu == 0) {  // a frictionless scene carries no spins and no history
    state_.particles.angular_velocity.clear();
    state_.particles.torque.clear();
    state_.history = ContactHistory{};
  }
}

void Engine::initialise_forces() {
  pair_forces_deferred_ = false;
  workspace_.forget_pairs();
  const ForceSummary s = evaluate_forces(law_, Mat3::Zero(), 0.0, state_, workspace_);
  stress_ = s.stress;
  update_time_step(s.max_normal_stiffness, s.max_tangential_stiffness);
}

void Engine::update_time_step(double k_normal, double k_tangential) {
  // The stiffest contact sets the step; a spin's stiffness is ~ K_T r^2 / (0.4 m R^2).
  const double floor_overlap = settings_.floor_overlap * 2.0 * min_radius_;
  const double k_floor = law_.normal_stiffness(floor_overlap, 0.5 * min_radius_);
  const double k = std::max({k_normal, 2.5 * k_tangential, k_floor});
  const double factor = settings_.relaxation == Relaxation::fire ? state_.fire.step_factor : 1.0;
  state_.time_step = settings_.fixed_time_step > 0
                         ? settings_.fixed_time_step
                         : factor * settings_.time_step_safety * std::sqrt(min_mass_ / k);
  // No overlap an elastic sphere can have makes a contact 1e8 times stiffer than the floor's:
  // a step this small (or NaN) comes from a state that diverged, and would run for ever.
  const double smallest = 1e-4 * factor * settings_.time_step_safety * std::sqrt(min_mass_ / k_floor);
  if (settings_.fixed_time_step <= 0 && !(state_.time_step >= smallest)) {
    std::ostringstream msg;
    msg << "step " << state_.step << ": the time step fell to " << state_.time_step << " s, below 1e-4 of the "
        << "stiffness time step of the softest contact (" << smallest * 1e4 << " s; stiffest contact "
        << k << " N/m): the state diverged";
    throw std::runtime_error(msg.str());
  }
}

// Half-kick with Cundall's local non-viscous damping: each force component is reduced by
// alpha |F| against the velocity's sign, so damping acts on accelerating motion only and needs
// no tuning to a frequency (what makes it fit for quasi-static relaxation).
namespace {

Vec3 damped(const Vec3& force, const Vec3& velocity, double alpha) {
  Vec3 f = force;
  if (alpha > 0)
    for (int c = 0; c < 3; ++c) {
      const double v = velocity[c];
      if (v != 0.0) f[c] -= alpha * std::abs(f[c]) * (v > 0 ? 1.0 : -1.0);
    }
  return f;
}

void kick_particle(Particles& p, std::int64_t a, double half_dt, double alpha, bool spins) {
  p.velocity[a] += (half_dt / p.mass[a]) * damped(p.force[a], p.velocity[a], alpha);
  if (spins)
    p.angular_velocity[a] += (half_dt / p.inertia[a]) * damped(p.torque[a], p.angular_velocity[a], alpha);
}

// The undamped half-kick (FIRE, plain Verlet) on raw views of the particle arrays: the same
// arithmetic as kick_particle with alpha = 0, without its damping branch and without the reloads
// of the vectors' data pointers that stores through std::vector otherwise cost.
// `factor` holds half_dt / m and half_dt / I per particle (Engine::kick_factors), the very
// quotients kick_particle forms.
struct UndampedKick {
  Vec3* v;
  Vec3* w;  // spins only
  const Vec3* f;
  const Vec3* t;  // spins only
  const double* factor;
  bool spins;

  static UndampedKick of(Particles& p, const double* factor) {
    const bool spins = p.rotates();
    return {p.velocity.data(), spins ? p.angular_velocity.data() : nullptr,
            p.force.data(),    spins ? p.torque.data() : nullptr, factor, spins};
  }
  void operator()(std::int64_t a) const {
    v[a] += factor[2 * a] * f[a];
    if (spins) w[a] += factor[2 * a + 1] * t[a];
  }
};

}  // namespace

const double* Engine::kick_factors(double half_dt) {
  const Particles& p = state_.particles;
  const std::size_t n = p.size();
  // Both half-kicks of a step use the same half_dt, and every step when dt is fixed: the
  // 2 N divisions once, not twice a step.
  if (kick_factors_.size() != 2 * n || !(kick_factors_half_dt_ == half_dt)) {
    kick_factors_.resize(2 * n);
    const bool spins = p.rotates();
    for (std::size_t a = 0; a < n; ++a) {
      kick_factors_[2 * a] = half_dt / p.mass[a];
      kick_factors_[2 * a + 1] = spins ? half_dt / p.inertia[a] : 0.0;
    }
    kick_factors_half_dt_ = half_dt;
  }
  return kick_factors_.data();
}

double Engine::kick_damping() const {
  return settings_.relaxation == Relaxation::local_damping ? settings_.damping : 0.0;
}

void Engine::kick(double half_dt) {
  Particles& p = state_.particles;
  const double alpha = kick_damping();
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const bool spins = p.rotates();
  if (alpha == 0.0) {
    const UndampedKick kick = UndampedKick::of(p, kick_factors(half_dt));
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
    for (std::int64_t a = 0; a < n; ++a) kick(a);
    return;
  }
#pragma omp parallel for schedule(static) if (n > parallel_threshold)
  for (std::int64_t a = 0; a < n; ++a) kick_particle(p, a, half_dt, alpha, spins);
}

// The first half-kick and the drift in one sweep over the particles, measuring on the way the
// largest displacement since the pair list was built (the rebuild criterion): one pass over the
// particle arrays and one parallel region instead of three. Returns the largest squared
// Cartesian displacement, and in max_speed2 the largest |v|^2 of the drift (infinity when the
// damped path does not measure it).
double Engine::kick_and_drift(double dt, const Mat3& H_inv, double& max_speed2) {
  Particles& p = state_.particles;
  const double alpha = kick_damping();
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const bool spins = p.rotates();
  const Mat3& H = state_.cell.H;
  const std::vector<Vec3>& at_build = state_.pairs.position_at_build;
  const bool listed = at_build.size() == p.size();
  double max_disp2 = 0;
  max_speed2 = std::numeric_limits<double>::infinity();  // unknown (the damped path)
  if (alpha == 0.0 && listed) {
    // The common case (FIRE, or undamped Verlet) on plain arrays (drift.hpp), writing on the way
    // the force routine's per-particle records (what its pair sweep reads): one pass over the
    // particles instead of two. In the sweep's blocks of particles, so each thread writes the
    // records of the particles whose pairs it sweeps.
    const bool friction = law_.friction > 0.0;
    auto raw = [](auto& v) { return v.empty() ? nullptr : v.data()->data(); };
    sweep::DriftInput in{};
    in.position = raw(p.position);
    in.velocity = raw(p.velocity);
    in.angular_velocity = spins ? raw(p.angular_velocity) : nullptr;
    in.force = raw(p.force);
    in.torque = spins ? raw(p.torque) : nullptr;
    in.kick_factor = kick_factors(0.5 * dt);
    in.position_at_build = raw(at_build);
    in.radius = p.radius.data();
    in.grain_stride = grain_stride(friction);
    in.grain = grain_records(workspace_, p.size(), friction);
    in.dt = dt;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) in.H_inv[3 * a + b] = H_inv(a, b), in.H[3 * a + b] = H(a, b);
    const auto drift = force_kernel() == ForceKernel::avx512 ? sweep::drift_avx512 : sweep::drift_scalar;
    // Blocks of particles shared out as the force routine shares them (thread_blocks), maxima
    // per thread (a cache line each).
    const int threads = team_threads(n);
    struct alignas(64) Most {
      sweep::DriftResult r;
    };
    std::vector<Most> most(static_cast<std::size_t>(threads));
    SharedItems blocks(thread_blocks(state_, workspace_, threads));
    for_each_item(threads, blocks, [&](std::int64_t block, int t) {
      const std::int64_t b = block * pair_block;
      const sweep::DriftResult r = drift(in, b, std::min(n, b + pair_block));
      sweep::DriftResult& m = most[static_cast<std::size_t>(t)].r;
      m.moved2 = std::max(m.moved2, r.moved2);
      m.speed2 = std::max(m.speed2, r.speed2);
    });
    max_speed2 = 0;
    for (const auto& [m] : most) {
      max_disp2 = std::max(max_disp2, m.moved2);
      max_speed2 = std::max(max_speed2, m.speed2);
    }
    workspace_.grain_written();
    return max_disp2;
  }
#pragma omp parallel for schedule(static) reduction(max : max_disp2) if (n > parallel_threshold)
  for (std::int64_t a = 0; a < n; ++a) {
    kick_particle(p, a, 0.5 * dt, alpha, spins);
    p.position[a] += dt * (H_inv * p.velocity[a]);
    if (listed) max_disp2 = std::max(max_disp2, (H * (p.position[a] - at_build[a])).squaredNorm());
  }
  return max_disp2;
}

void Engine::fire_mix() {
  Particles& p = state_.particles;
  FireVariables& f = state_.fire;
  const FireParameters& par = settings_.fire;
  const bool spins = p.rotates();
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  // Power and norms in mass-weighted form (F/m . v), so light and heavy grains mix alike.
  const auto sums = fixed_order_sum<3>(n, [&](std::int64_t a) {
    const Vec3 acc = p.force[a] / p.mass[a];
    std::array<double, 3> t{acc.dot(p.velocity[a]), p.velocity[a].squaredNorm(), acc.squaredNorm()};
    if (spins) {
      const Vec3 wacc = p.torque[a] / p.inertia[a];
      const double R = p.radius[a];  // spins weighted by R^2 to compare with translations
      t[0] += R * R * wacc.dot(p.angular_velocity[a]);
      t[1] += R * R * p.angular_velocity[a].squaredNorm();
      t[2] += R * R * wacc.squaredNorm();
    }
    return t;
  });
  const double power = sums[0];
  if (power > 0.0) {
    const double scale = sums[2] > 0 ? f.alpha * std::sqrt(sums[1] / sums[2]) : 0.0;
    const int threads = team_threads(n);
    SharedItems blocks = SharedItems::even((n + pair_block - 1) / pair_block, threads);
    for_each_item(threads, blocks, [&](std::int64_t b, int) {
      for (std::int64_t a = b * pair_block; a < std::min(n, (b + 1) * pair_block); ++a) {
        p.velocity[a] = (1.0 - f.alpha) * p.velocity[a] + scale * (p.force[a] / p.mass[a]);
        if (spins)
          p.angular_velocity[a] = (1.0 - f.alpha) * p.angular_velocity[a] + scale * (p.torque[a] / p.inertia[a]);
      }
    });
    if (++f.downhill_steps > par.delay) {
      f.step_factor = std::min(f.step_factor * par.f_increase, par.max_step_factor);
      f.alpha *= par.f_alpha;
    }
  } else {
    for (auto& v : p.velocity) v.setZero();
    for (auto& w : p.angular_velocity) w.setZero();
    f.downhill_steps = 0;
    f.step_factor = std::max(f.step_factor * par.f_decrease, 0.1);
    f.alpha = par.alpha_start;
  }
}

// What lets the force routine skip idle packs (ForceWorkspace::skip_idle_packs): a bound on how
// much any listed pair's surface gap changed in this step. The branch l = H (s_j + shift - s_i)
// changes by dt (v_j - v_i) + dt D l_old (H_new = (I + dt D) H_old, and the drift moves H s by
// dt v), so |delta |l|| <= dt (2 v_max + |D|_F |l_old|), with |l_old| below the list's cut-off
// plus twice the skin (a listed pair drifts apart by less than that before a rebuild). Doubled,
// plus a little, for the rounding of the distances compared. Unknown speeds (the damped drift):
// no skipping.
void Engine::update_gap_budget(double dt, const Mat3& D, double max_speed2) {
  const bool skip = settings_.skip_idle_packs && law_.friction > 0.0 && std::isfinite(max_speed2);
  workspace_.skip_idle_packs(skip);  // off: this step's motion is not in the budget
  if (!skip) return;
  const double reach = 2.0 * state_.pairs.max_radius + 2.0 * state_.pairs.skin;
  const double bound = dt * (2.0 * std::sqrt(max_speed2) + D.norm() * reach);
  workspace_.widen_gap_budget(2.0 * bound + 1e-12 * reach);
}

void Engine::step(const ServoTargets& servo) { advance(servo_strain_rate(servo, stress_)); }

void Engine::step(const Mat3& velocity_gradient) { advance(velocity_gradient); }

StepPhases Engine::phases() const {
  StepPhases p = phases_;
  p.sweep = workspace_.sweep_seconds();
  p.gather = workspace_.gather_seconds();
  return p;
}

void Engine::advance(const Mat3& D) {
  using Clock = std::chrono::steady_clock;
  const bool timed = settings_.time_phases;
  workspace_.time_phases(timed);
  auto lap = [timed, last = timed ? Clock::now() : Clock::time_point{}](double& into) mutable {
    if (!timed) return;
    const auto now = Clock::now();
    into += std::chrono::duration<double>(now - last).count();
    last = now;
  };
  // A frictional state without spins yet (the first evaluation would add them): added now, so
  // the drift can write the sweep's records of v and w (zero spins, as that evaluation gives).
  if (law_.friction > 0.0 && !state_.particles.rotates()) {
    state_.particles.angular_velocity.assign(state_.particles.size(), Vec3::Zero());
    state_.particles.torque.assign(state_.particles.size(), Vec3::Zero());
    kick_factors_.clear();
  }
  const double dt = state_.time_step;
  state_.servo.strain_rate = D;

  const Mat3 H_old = state_.cell.H;
  state_.cell.H = (Mat3::Identity() + dt * D) * H_old;
  state_.strain += dt * 0.5 * (D + D.transpose());
  double max_speed2 = 0;
  const double max_disp2 = kick_and_drift(dt, state_.cell.H.inverse(), max_speed2);
  lap(phases_.drift);
  const bool listed = state_.pairs.position_at_build.size() == state_.particles.size();
  if (!listed || needs_rebuild(state_.pairs, max_disp2, state_.cell)) rebuild_pairs();
  update_gap_budget(dt, D, max_speed2);
  lap(phases_.rebuild);
  // The second half-kick undamped: in the force routine's gather (bitwise Engine::kick's).
  const bool kick_in_gather = kick_damping() == 0.0 && (law_.friction > 0.0) == state_.particles.rotates();
  const ForceSummary s = evaluate_forces(law_, state_.cell.H - H_old, dt, state_, workspace_, PairForceOutput::deferred,
                                         kick_in_gather ? kick_factors(0.5 * dt) : nullptr);
  pair_forces_deferred_ = law_.friction > 0.0;
  stress_ = s.stress;
  skipped_packs_ += s.skipped_packs;
  double forces = 0;  // the workspace has the sweep's and the gather's share
  lap(forces);
  if (!kick_in_gather) kick(0.5 * dt);
  if (settings_.relaxation == Relaxation::fire) fire_mix();

  state_.time += dt;
  ++state_.step;
  ++state_.stage_step;
  update_time_step(s.max_normal_stiffness, s.max_tangential_stiffness);
  lap(phases_.rest);
  ++phases_.steps;
}

}  // namespace dem
