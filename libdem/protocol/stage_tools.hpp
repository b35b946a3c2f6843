#pragma once
// What the stages share (stages.cpp, triaxial.cpp): how often they check for equilibrium, how
// they drive the cell between checks, and the affine estimate they correct the cell with.
#include <cstdint>

#include "libdem/engine/engine.hpp"
#include "libdem/protocol/scene.hpp"
#include "libdem/protocol/stages.hpp"

namespace dem {

inline constexpr std::int64_t equilibrium_check_interval = 100;

// ServoState::mode: how a stage moves the cell until its next check.
enum CellDrive : std::int64_t { servo_on_stress = 0, hold_cell = 1, ramp_strain = 2, shear_axially = 3 };

// The affine (Voigt) stiffness between diagonal strains and diagonal stresses of the contact
// network, C_ab = (1/V) sum K_N r^2 n_a^2 n_b^2. It bounds the relaxed one from above, so a
// correction based on it undershoots and never overshoots.
Mat3 affine_diagonal_stiffness(const State& state, const HertzMindlin& law);

double mean_diameter(const Particles& p);

// One step with the cell held still (hold_cell) or ramped at the rate stored in
// state.servo.strain_rate (ramp_strain), which stays stored until the stage's next check.
void step_held_or_ramped(Engine& engine);

// After every step of a stage: the history row and the restart checkpoint when their intervals
// say so; true if hooks.stop asks to stop here.
bool after_step(const Scene& scene, const Engine& engine, const RunHooks& hooks);

// False if the run was stopped by hooks.stop before the stage finished.
bool run_triaxial(const Scene& scene, const TriaxialStage& stage, Engine& engine, const RunHooks& hooks,
                  StageReport& report);

}  // namespace dem
