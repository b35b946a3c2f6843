// The constant-pressure triaxial stage (scene.hpp, TriaxialStage). Two phases alternate,
// chosen by ServoState::mode so that a restart resumes in the same one:
//  - shear_axially: every step eps33 decreases by strain_per_step (of the stiffness time step:
//    the physical rate does not change when FIRE lengthens the step), while the lateral stresses
//    follow the target sigma_11 = sigma_22 = (-3p - sigma_33)/2 that keeps the mean pressure p.
//    The servo sees the affine response of the cell at once (particles sit in reduced
//    coordinates), so a high gain is stable; its error is about the lateral rate needed
//    (~ half the axial one) over gain x cap.
//  - at a star point (gamma / Phi0 reached): eps33 is held and, as in the compress stage, the
//    lateral axes are servoed, held still while the packing relaxes, or ramped by the affine
//    estimate, until the unbalanced force ratio and the lateral stress errors are both tight.
#include <chrono>
#include <cmath>
#include <sstream>

#include "libdem/protocol/stage_tools.hpp"

namespace dem {

namespace {

// Outside this lateral stress error the star-point relaxation servos instead of holding still.
constexpr double servo_band = 10.0;  // x star_stress_tolerance

double shear_strain(const Mat3& strain) { return -(strain(2, 2) - 0.5 * (strain(0, 0) + strain(1, 1))) / 2.0; }

double lateral_target(const TriaxialStage& stage, const Mat3& stress) { return 0.5 * (-3.0 * stage.pressure - stress(2, 2)); }

double lateral_error(const TriaxialStage& stage, const Mat3& stress) {
  const double target = lateral_target(stage, stress);
  return std::max(std::abs(stress(0, 0) / target - 1.0), std::abs(stress(1, 1) / target - 1.0));
}

double axial_rate(const TriaxialStage& stage, const State& state) {
  return -stage.strain_per_step / (state.time_step / state.fire.step_factor);
}

ServoTargets lateral_servo(const TriaxialStage& stage, const State& state, const Mat3& stress, double axis3_rate) {
  ServoTargets t;
  t.stress_controlled = {true, true, false};
  const double target = lateral_target(stage, stress);
  t.stress = Vec3(target, target, 0.0);
  t.strain_rate = Vec3(0.0, 0.0, axis3_rate);
  t.gain = stage.lateral_gain;
  t.max_strain_rate = stage.lateral_rate_factor * std::abs(axial_rate(stage, state));
  return t;
}

// The lateral strains that take sigma_11 and sigma_22 to their target by the affine estimate,
// eps33 held: sum_b (C_ab + C_3b / 2) d eps_b = target_a - sigma_a for a, b in {1, 2} (the
// target moves with sigma_33 by -1/2 of its change).
Vec3 lateral_correction(const TriaxialStage& stage, const State& state, const HertzMindlin& law, const Mat3& stress) {
  const Mat3 C = affine_diagonal_stiffness(state, law);
  Eigen::Matrix2d M;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) M(a, b) = C(a, b) + 0.5 * C(2, b);
  const double target = lateral_target(stage, stress);
  const Eigen::Vector2d d = M.lu().solve(Eigen::Vector2d(target - stress(0, 0), target - stress(1, 1)));
  return Vec3(d.x(), d.y(), 0.0);
}

StarPoint star_point(const TriaxialStage& stage, const State& state, const Observables& o, std::int64_t index) {
  StarPoint sp;
  sp.index = index;
  sp.gamma = o.shear_strain;
  sp.gamma_over_phi0 = o.shear_strain / stage.phi0;
  sp.pressure = o.pressure;
  sp.q = o.q;
  sp.volume_strain = o.volume_strain;
  sp.phi0 = stage.phi0;
  sp.phi0_overlaps = overlap_volume_strain(state);
  return sp;
}

}  // namespace

bool run_triaxial(const Scene& scene, const TriaxialStage& stage, Engine& engine, const RunHooks& hooks,
                  StageReport& report) {
  State& state = engine.mutable_state();
  const auto n_star = static_cast<std::int64_t>(stage.star_points.size());
  // Once per stage: a star point at gamma = 0 is written (with its restart) at stage_step 0 too,
  // and resuming from it must not set the stage up again (initialise_forces re-carries the
  // tangential forces, which is not bitwise idempotent).
  if (state.stage_step == 0 && state.star_index == 0) {
    engine.set_friction(stage.friction);
    engine.initialise_forces();
    // Strains are measured from the isotropic state the test starts from.
    state.reference_cell = state.cell.H;
    state.strain = Mat3::Zero();
    state.servo.mode = stage.star_points.front() <= 0 ? hold_cell : shear_axially;
    state.servo.strain_rate = Mat3::Zero();
  }
  const double n_stages = static_cast<double>(scene.stages.size() - 1);
  const double last_star = stage.star_points.back();

  while (state.star_index < n_star) {
    const double next_star = stage.star_points[static_cast<std::size_t>(state.star_index)];
    if (state.servo.mode != shear_axially && state.stage_step % equilibrium_check_interval == 0) {
      const Observables o = measure(engine.state());
      const double error = lateral_error(stage, o.stress);
      if (hooks.progress) {
        std::ostringstream status;
        status << "star " << state.star_index << " gamma/Phi0=" << o.shear_strain / stage.phi0
               << " p=" << o.pressure / 1e3 << " kPa ufr=" << o.unbalanced_force_ratio;
        hooks.progress((static_cast<double>(state.stage_index - 1) + std::min(1.0, next_star / std::max(last_star, 1e-300))) / n_stages,
                       status.str());
      }
      if (o.unbalanced_force_ratio <= stage.star_unbalanced_force_ratio && error <= stage.star_stress_tolerance) {
        const StarPoint sp = star_point(stage, state, o, state.star_index);
        ++state.star_index;
        state.servo.mode = shear_axially;
        state.servo.strain_rate = Mat3::Zero();
        if (hooks.history_row) hooks.history_row(o);
        if (hooks.star_checkpoint) hooks.star_checkpoint(state, stage.checkpoint + "-" + std::to_string(sp.index), sp);
        continue;
      }
      if (error > servo_band * stage.star_stress_tolerance) {
        state.servo.mode = servo_on_stress;
      } else if (o.unbalanced_force_ratio > stage.star_unbalanced_force_ratio) {
        state.servo.mode = hold_cell;
      } else {
        const double duration = equilibrium_check_interval * state.time_step;
        state.servo.mode = ramp_strain;
        state.servo.strain_rate = (lateral_correction(stage, state, engine.law(), o.stress) / duration).asDiagonal();
      }
    }
    if (state.stage_step >= stage.max_steps) {
      const Observables o = measure(engine.state());
      std::ostringstream msg;
      msg << "scene " << scene.path << ": stage " << state.stage_index + 1 << " (triaxial) did not reach star point "
          << state.star_index << " (gamma/Phi0 = " << next_star << ") in max_steps = " << stage.max_steps
          << " (gamma/Phi0 = " << o.shear_strain / stage.phi0 << ", unbalanced force ratio " << o.unbalanced_force_ratio
          << ", target " << stage.star_unbalanced_force_ratio << "; lateral stress error "
          << lateral_error(stage, o.stress) << ", target " << stage.star_stress_tolerance << ")";
      throw StageFailure(msg.str());
    }

    switch (state.servo.mode) {
      case shear_axially: {
        const auto t0 = std::chrono::steady_clock::now();
        engine.step(lateral_servo(stage, state, engine.stress(), axial_rate(stage, state)));
        ++report.shear_steps;
        report.shear_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        break;
      }
      case servo_on_stress: {
        ServoTargets t = lateral_servo(stage, state, engine.stress(), 0.0);
        t.dead_band = 0.5 * stage.star_stress_tolerance;
        engine.step(t);
        break;
      }
      default:
        step_held_or_ramped(engine);
    }
    if (state.servo.mode == shear_axially && shear_strain(state.strain) >= next_star * stage.phi0) {
      state.servo.mode = hold_cell;  // star point reached: relax, checked from the next interval on
      state.servo.strain_rate = Mat3::Zero();
    }
    if (after_step(scene, engine, hooks)) return false;
    if (state.servo.mode == shear_axially && hooks.progress && state.stage_step % equilibrium_check_interval == 0) {
      const double g = shear_strain(state.strain) / stage.phi0;
      std::ostringstream status;
      status << "triaxial gamma/Phi0=" << g << " -> star " << state.star_index;
      hooks.progress((static_cast<double>(state.stage_index - 1) + std::min(1.0, g / std::max(last_star, 1e-300))) / n_stages,
                     status.str());
    }
  }
  return true;
}

}  // namespace dem
