#pragma once
// The engine's complete state: everything a bit-exact restart needs, and nothing else.
// The checkpoint writes it verbatim (/parameters/restart) beside the H5MD view of it.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "libdem/core/cell.hpp"
#include "libdem/force/neighbours.hpp"
#include "libdem/core/particles.hpp"

namespace dem {

// Tangential history per pair of the pair list; empty vectors in a frictionless scene.
struct ContactHistory {
  std::vector<Vec3> tangential_force;  // stored f_T on `second` (see contact_law.hpp)
  std::vector<Vec3> normal;            // n at the last evaluation; zero when not in contact
  std::vector<std::uint8_t> sliding;   // 1 if |f_T| was capped at mu f_N
  bool empty() const { return tangential_force.empty(); }
};

// Results of the last force evaluation, per pair of the pair list (zero where not touching).
struct PairForces {
  // True after an evaluation that left them to be computed when asked for (the DEM step with
  // friction; Engine::state() fills them): the arrays are then empty and must not be read.
  bool deferred = false;
  std::vector<Vec3> force;    // F, exerted by `first` on `second`
  std::vector<Vec3> normal;   // n
  std::vector<double> normal_force;  // f_N (> 0 compressive), 0 if not touching
  std::vector<double> overlap;       // delta, <= 0 if not touching
  std::vector<double> distance;      // |l|
};

// Cell control for one step: which diagonal components follow a stress target.
struct ServoState {
  Mat3 strain_rate = Mat3::Zero();  // the cell's velocity gradient applied in the last step, 1/s
  // How a stage drives the cell between its equilibrium checks (stages.cpp): 0 servo on the
  // stress, 1 hold the cell still while the packing relaxes, 2 ramp at the stored strain_rate.
  std::int64_t mode = 0;
};

// FIRE's adaptive variables (see engine.hpp); untouched by local damping.
struct FireVariables {
  double alpha = 0.1;         // velocity mixing
  double step_factor = 1.0;   // dt / stiffness time step
  std::int64_t downhill_steps = 0;
};

struct State {
  Particles particles;
  Cell cell;
  Mat3 reference_cell = Mat3::Identity();  // H of the state strains are measured from
  Mat3 strain = Mat3::Zero();              // accumulated sym(dH H^-1) since reference (log strain
                                           // for a diagonal path), tension positive
  PairList pairs;
  ContactHistory history;
  PairForces pair_forces;
  ServoState servo;
  FireVariables fire;
  double friction = 0;          // current mu (stages may change it)
  double time_step = 0;         // dt used by the next step, s
  double time = 0;              // s
  std::int64_t step = 0;
  std::int64_t stage_index = 0; // which stage of the scene is running
  std::int64_t stage_step = 0;  // steps done in that stage
  std::int64_t star_index = 0;  // triaxial stage: the next star point to reach
  std::string rng_state;        // std::mt19937_64 state as text (exact)
};

// Throws if state.pair_forces were deferred and not filled: `who` read a state through a
// reference kept across engine steps instead of through Engine::state().
inline void expect_pair_forces(const State& state, const char* who) {
  if (state.pair_forces.deferred)
    throw std::logic_error(std::string(who) + ": the state's pair forces were not computed after the last step "
                           "(read the state through Engine::state())");
}

}  // namespace dem
