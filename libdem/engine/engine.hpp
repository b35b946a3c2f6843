#pragma once
// The time stepper: velocity Verlet in reduced coordinates with a homogeneously deforming cell,
// Cundall's local non-viscous damping for quasi-static relaxation, and a time step derived from
// the stiffest current contact.
#include "libdem/contact/contact_law.hpp"
#include "libdem/force/forces.hpp"
#include "libdem/protocol/servo.hpp"
#include "libdem/core/state.hpp"

namespace dem {

enum class Relaxation { local_damping, fire };

// FIRE (Bitzek et al. 2006, with the FIRE 2.0 half-step correction of Guenole et al. 2020):
// velocities are mixed towards the force direction while the power F.v stays positive and are
// zeroed when it turns negative; the step grows while going downhill. It needs only forces and
// power, so it works with torques and friction too.
struct FireParameters {
  double alpha_start = 0.1, f_alpha = 0.99, f_increase = 1.1, f_decrease = 0.5;
  double max_step_factor = 2.5;  // dt_max = this * the stiffness time step
  int delay = 5;                 // steps downhill before dt grows
};

struct EngineSettings {
  Material material;
  double time_step_safety = 0.2;  // dt = safety * sqrt(m_min / k_max)
  double skin = 0;                // Verlet skin, m
  Relaxation relaxation = Relaxation::fire;
  double damping = 0.7;           // local damping coefficient in [0, 1) (local_damping only)
  FireParameters fire;
  double fixed_time_step = 0;     // > 0: use this dt instead (benchmarks against other codes)
  double floor_overlap = 1e-4;    // k_max is at least K_N at this overlap / (2 R_min): the gas's dt
  // Skip the pair sweep's idle packs while the motion cannot have closed their gaps
  // (ForceWorkspace::skip_idle_packs): the same results, less work. False for a test's reference.
  bool skip_idle_packs = true;
  bool time_phases = false;       // accumulate StepPhases (a benchmark's breakdown)
};

// Wall time of the DEM step's phases, summed over steps (EngineSettings::time_phases).
struct StepPhases {
  double drift = 0;    // first half-kick, drift, the sweep's particle records
  double rebuild = 0;  // neighbour-list builds
  double sweep = 0;    // the pair sweep (contact law, history, virial)
  double gather = 0;   // per-particle sums, and the second half-kick when it is done there
  double rest = 0;     // a second half-kick done apart (damping), FIRE, the time step
  std::int64_t steps = 0;
  StepPhases& operator+=(const StepPhases& o) {
    drift += o.drift, rebuild += o.rebuild, sweep += o.sweep, gather += o.gather, rest += o.rest;
    steps += o.steps;
    return *this;
  }
};

class Engine {
 public:
  Engine(EngineSettings settings, State state);

  // One step with the cell under `servo`. Rebuilds the pair list when the skin is used up.
  void step(const ServoTargets& servo);
  // One step with a prescribed cell velocity gradient (1/s, any 3x3: H -> (I + dt L) H), e.g. a
  // probe's shear. The same step as the servo one; only where L comes from differs.
  void step(const Mat3& velocity_gradient);
  // Changes mu; a frictionless -> frictional switch allocates spins and history.
  void set_friction(double mu);
  // Forces from the current positions with no motion (a fresh state, or after set_friction).
  void initialise_forces();

  // The complete state. A step leaves the per-pair forces (state.pair_forces) to be computed
  // when asked for (fill_pair_forces: bitwise what the step would have stored, at the cost of
  // a fifth of a step), so these fill them first if a step has run since; a reference kept
  // across steps sees them empty (size 0) until then, never stale.
  const State& state() const;
  State& mutable_state();
  // The same without filling the pair forces (state.pair_forces may be empty and flagged
  // deferred, and reading them throws): for what a caller reads every step, such as counters,
  // the time step or the history's sliding flags.
  const State& state_without_pair_forces() const { return state_; }
  // The cell control's stored state, for a stage that sets it between steps (no fill).
  ServoState& servo() { return state_.servo; }
  const EngineSettings& settings() const { return settings_; }
  const HertzMindlin& law() const { return law_; }
  // Love–Weber contact stress of the last force evaluation (what the servo sees).
  const Mat3& stress() const { return stress_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  // Idle packs of pairs the force routine did not evaluate, over this engine's steps.
  std::int64_t skipped_packs() const { return skipped_packs_; }
  StepPhases phases() const;

 private:
  void rebuild_pairs();
  void advance(const Mat3& velocity_gradient);
  void kick(double half_dt);
  double kick_and_drift(double dt, const Mat3& H_inv, double& max_speed2);
  void update_gap_budget(double dt, const Mat3& velocity_gradient, double max_speed2);
  double kick_damping() const;
  const double* kick_factors(double half_dt);
  void fire_mix();
  void update_time_step(double k_normal, double k_tangential);

  EngineSettings settings_;
  State state_;
  HertzMindlin law_;
  double min_mass_ = 0, min_radius_ = 0;
  Mat3 stress_ = Mat3::Zero();
  std::int64_t rebuilds_ = 0, skipped_packs_ = 0;
  StepPhases phases_;  // drift, rebuild, rest and steps (sweep and gather: the workspace's)
  // Scratch of the force routine, reused across steps (no state); mutable with the flag below:
  // state() const fills the deferred pair forces.
  mutable ForceWorkspace workspace_;
  mutable bool pair_forces_deferred_ = false;
  // half_dt / m and half_dt / I per particle for kick_factors_half_dt_ (the undamped kicks').
  std::vector<double> kick_factors_;
  double kick_factors_half_dt_ = 0;
};

}  // namespace dem
