#include "libdem/protocol/stages.hpp"

#include "libdem/protocol/stage_tools.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

namespace dem {

namespace {

constexpr double coarse_pressure_tolerance = 0.02;

double uniform01(std::mt19937_64& rng) {  // portable: the same doubles on every platform
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

std::string save_rng(const std::mt19937_64& rng) {
  std::ostringstream s;
  s << rng;
  return s.str();
}

// Numbers the particles along the bins of a grid (z, then y, then x): particles that touch are
// then close in memory, and so are the pairs of the Verlet list, which is built particle by
// particle. In reduced coordinates compression is affine, so the order stays good all run long.
void sort_spatially(Particles& p, int bins) {
  const std::size_t n = p.size();
  std::vector<std::pair<std::int64_t, std::size_t>> key(n);
  for (std::size_t a = 0; a < n; ++a) {
    const auto b = [&](int c) { return std::min<std::int64_t>(bins - 1, static_cast<std::int64_t>(p.position[a][c] * bins)); };
    key[a] = {(b(2) * bins + b(1)) * bins + b(0), a};
  }
  std::sort(key.begin(), key.end());
  std::vector<Vec3> position(n);
  std::vector<double> radius(n);
  for (std::size_t a = 0; a < n; ++a) {
    position[a] = p.position[key[a].second];
    radius[a] = p.radius[key[a].second];
  }
  p.position = std::move(position);
  p.radius = std::move(radius);
}

void place_gas(const Scene& scene, State& state, std::mt19937_64& rng, double solid_fraction) {
  const std::size_t n = static_cast<std::size_t>(scene.count);
  Particles& p = state.particles;
  const double R = 0.5 * scene.diameter;
  p.radius.resize(n);
  double solid = 0;
  for (auto& r : p.radius) {
    r = R * (1.0 + scene.dispersity * (2.0 * uniform01(rng) - 1.0));
    solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  const double L = std::cbrt(solid / solid_fraction);
  state.cell.H = L * Mat3::Identity();
  state.reference_cell = state.cell.H;

  // Random sequential addition with a grid of cells no smaller than the largest diameter.
  const double r_max = R * (1.0 + scene.dispersity);
  const int bins = std::max(1, static_cast<int>(L / (2.0 * r_max)));
  std::vector<std::vector<std::int32_t>> grid(static_cast<std::size_t>(bins) * bins * bins);
  auto bin = [&](double s) { return std::min(bins - 1, static_cast<int>(s * bins)); };
  p.position.resize(n);
  const std::int64_t max_attempts = 1000 * static_cast<std::int64_t>(n) + 100000;
  std::int64_t attempts = 0;
  for (std::size_t a = 0; a < n; ++a) {
    for (;;) {
      if (++attempts > max_attempts) {
        std::ostringstream msg;
        msg << "scene " << scene.path << ": [[stage]] generate solid_fraction = " << solid_fraction
            << " is too dense for random sequential addition (placed " << a << " of " << n << ")";
        throw StageFailure(msg.str());
      }
      const Vec3 s(uniform01(rng), uniform01(rng), uniform01(rng));
      const int bx = bin(s.x()), by = bin(s.y()), bz = bin(s.z());
      bool free = true;
      for (int dz = -1; dz <= 1 && free; ++dz)
        for (int dy = -1; dy <= 1 && free; ++dy)
          for (int dx = -1; dx <= 1 && free; ++dx) {
            const int x = (bx + dx + bins) % bins, y = (by + dy + bins) % bins, z = (bz + dz + bins) % bins;
            for (std::int32_t b : grid[(static_cast<std::size_t>(z) * bins + y) * bins + x]) {
              Vec3 d = p.position[b] - s;
              for (int c = 0; c < 3; ++c) d[c] -= std::round(d[c]);
              const double reach = p.radius[a] + p.radius[b];
              if ((L * d).squaredNorm() < reach * reach) {
                free = false;
                break;
              }
            }
          }
      if (free) {
        p.position[a] = s;
        grid[(static_cast<std::size_t>(bz) * bins + by) * bins + bx].push_back(static_cast<std::int32_t>(a));
        break;
      }
    }
  }
  sort_spatially(p, bins);
  p.image.assign(n, Int3::Zero());
  p.velocity.assign(n, Vec3::Zero());
  p.force.assign(n, Vec3::Zero());
  set_solid_sphere_masses(p, scene.material.density);
  p.id.resize(n);
  for (std::size_t a = 0; a < n; ++a) p.id[a] = static_cast<std::int64_t>(a);
}

double stage_progress(const CompressStage& stage, const Observables& o) {
  // Half for reaching the pressure (log scale), half for the unbalanced force ratio.
  const double p = std::max(o.pressure, stage.pressure * 1e-6);
  const double reach = std::clamp(1.0 + std::log10(p / stage.pressure) / 6.0, 0.0, 1.0);
  const double ufr = std::max(o.unbalanced_force_ratio, stage.unbalanced_force_ratio);
  const double settle = o.n_contacts == 0 ? 0.0
      : std::clamp(std::log10(ufr) / std::log10(stage.unbalanced_force_ratio), 0.0, 1.0);
  return 0.5 * reach + 0.5 * settle * reach;
}

// Largest relative error of the three diagonal stresses against -pressure.
double axis_stress_error(const CompressStage& stage, const Observables& o) {
  double worst = 0;
  for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(-o.stress(a, a) / stage.pressure - 1.0));
  return worst;
}

// How the cell moves until the next check. Far from the target stress the servo drives it;
// close to it the cell is held still while the packing relaxes (a moving cell keeps stirring it,
// and FIRE converges far faster at fixed volume); once relaxed, a ramp over one check interval
// applies the affine estimate of the diagonal strains still needed.
void choose_cell_drive(const CompressStage& stage, const Observables& o, const HertzMindlin& law, State& state) {
  if (o.n_contacts == 0 || axis_stress_error(stage, o) > coarse_pressure_tolerance) {
    state.servo.mode = servo_on_stress;
  } else if (o.unbalanced_force_ratio > stage.unbalanced_force_ratio) {
    state.servo.mode = hold_cell;
  } else {
    // d sigma_a = C_ab d eps_b, tension positive: the strains that take sigma_aa to -pressure.
    const Vec3 stress_error = Vec3::Constant(-stage.pressure) - o.stress.diagonal();
    const Vec3 strain = affine_diagonal_stiffness(state, law).ldlt().solve(stress_error);
    const double duration = equilibrium_check_interval * state.time_step;
    state.servo.mode = ramp_strain;
    state.servo.strain_rate = (strain / duration).asDiagonal();
  }
}

bool in_equilibrium(const CompressStage& stage, const Observables& o) {
  return o.n_contacts > 0 && axis_stress_error(stage, o) <= stage.pressure_tolerance &&
         o.unbalanced_force_ratio <= stage.unbalanced_force_ratio;
}

// False if the run was stopped by hooks.stop before the stage finished.
bool run_compress(const Scene& scene, const CompressStage& stage, Engine& engine, const RunHooks& hooks) {
  State& state = engine.mutable_state();
  if (state.stage_step == 0) {
    engine.set_friction(stage.friction);
    engine.initialise_forces();
    state.servo.mode = servo_on_stress;
  }
  const double n_stages = static_cast<double>(scene.stages.size() - 1);  // generate is instant
  ServoTargets servo;
  servo.stress_controlled = {true, true, true};
  servo.stress = Vec3::Constant(-stage.pressure);
  servo.gain = stage.gain;
  servo.dead_band = 0.5 * stage.pressure_tolerance;
  const double diameter = mean_diameter(state.particles);

  for (;;) {
    if (state.stage_step > 0 && state.stage_step % equilibrium_check_interval == 0) {
      const Observables o = measure(engine.state());
      if (hooks.progress) {
        std::ostringstream status;
        status << (stage.relax ? "relax" : "compress") << " p=" << o.pressure / 1e3
               << " kPa phi=" << o.solid_fraction << " ufr=" << o.unbalanced_force_ratio;
        hooks.progress((static_cast<double>(state.stage_index - 1) + stage_progress(stage, o)) / n_stages,
                       status.str());
      }
      if (in_equilibrium(stage, o)) break;
      if (state.stage_step >= stage.max_steps) {
        std::ostringstream msg;
        msg << "scene " << scene.path << ": stage " << state.stage_index + 1 << " ("
            << (stage.relax ? "relax" : "compress") << ") did not reach equilibrium in max_steps = "
            << stage.max_steps << " (p = " << o.pressure << " Pa, target " << stage.pressure
            << "; unbalanced force ratio " << o.unbalanced_force_ratio << ", target "
            << stage.unbalanced_force_ratio << ")";
        throw StageFailure(msg.str());
      }
      choose_cell_drive(stage, o, engine.law(), state);
    }
    if (state.servo.mode == servo_on_stress) {
      const double p = -engine.stress().trace() / 3.0;
      const double gas_rate = stage.gas_strain_per_step / state.time_step;
      // Fast while the packing is a gas; then the inertial number at the target pressure.
      servo.max_strain_rate = p < 0.01 * stage.pressure
          ? gas_rate
          : std::min(gas_rate, inertial_strain_rate(stage.max_inertial_number, diameter,
                                                    scene.material.density, stage.pressure));
      engine.step(servo);
    } else {
      step_held_or_ramped(engine);
    }
    if (after_step(scene, engine, hooks)) return false;
  }
  if (hooks.history_row) hooks.history_row(measure(engine.state()));
  return true;
}

}  // namespace

Mat3 affine_diagonal_stiffness(const State& state, const HertzMindlin& law) {
  expect_pair_forces(state, "affine_diagonal_stiffness");
  const PairForces& pf = state.pair_forces;
  Mat3 C = Mat3::Zero();
  for (std::size_t k = 0; k < pf.overlap.size(); ++k) {
    if (pf.overlap[k] <= 0) continue;
    const double Ri = state.particles.radius[state.pairs.first[k]], Rj = state.particles.radius[state.pairs.second[k]];
    const double kr2 = law.normal_stiffness(pf.overlap[k], HertzMindlin::effective_radius(Ri, Rj)) *
                       pf.distance[k] * pf.distance[k];
    const Vec3 n2 = pf.normal[k].cwiseProduct(pf.normal[k]);
    C += kr2 * n2 * n2.transpose();
  }
  return C / state.cell.volume();
}

void step_held_or_ramped(Engine& engine) {
  ServoState& servo = engine.servo();  // not mutable_state(): that would fill the pair forces every step
  ServoTargets fixed;
  fixed.stress_controlled = {false, false, false};
  fixed.strain_rate = servo.mode == ramp_strain ? Vec3(servo.strain_rate.diagonal()) : Vec3::Zero();
  const Mat3 kept = servo.strain_rate;
  engine.step(fixed);
  servo.strain_rate = kept;  // the ramp's rate stays stored until the next check
}

namespace {

double largest_target_pressure(const Scene& scene) {
  double p = 0;
  for (const Stage& stage : scene.stages) {
    if (const auto* c = std::get_if<CompressStage>(&stage)) p = std::max(p, c->pressure);
    if (const auto* t = std::get_if<TriaxialStage>(&stage)) p = std::max(p, t->pressure);
  }
  return p;
}

// A quasi-static run keeps its kinetic energy far below p V (I^2 of it, I ~ 1e-2 at most) and its
// pressure near its targets. A run past either bound by orders of magnitude has diverged (an
// unstable time step, a state edited into nonsense): stopped with the reason, not run to max_steps.
void check_not_diverged(const Scene& scene, const Engine& engine) {
  const State& s = engine.state_without_pair_forces();
  const double p_max = largest_target_pressure(scene), volume = s.cell.volume();
  const double pressure = -engine.stress().trace() / 3.0;
  double kinetic = 0;
  const Particles& pt = s.particles;
  for (std::size_t a = 0; a < pt.size(); ++a) {
    kinetic += 0.5 * pt.mass[a] * pt.velocity[a].squaredNorm();
    if (pt.rotates()) kinetic += 0.5 * pt.inertia[a] * pt.angular_velocity[a].squaredNorm();
  }
  const bool pressure_exploded = !(std::abs(pressure) <= 1e3 * p_max);
  const bool energy_exploded = !(kinetic <= p_max * volume);
  if (!pressure_exploded && !energy_exploded) return;
  std::ostringstream msg;
  msg << "scene " << scene.path << ": the run diverged at step " << s.step << " (stage " << s.stage_index + 1 << "): ";
  if (pressure_exploded)
    msg << "pressure " << pressure << " Pa, beyond 1000 x the scene's largest target " << p_max << " Pa";
  else
    msg << "kinetic energy " << kinetic << " J, beyond p V = " << p_max * volume
        << " J (the largest target pressure times the cell's volume)";
  msg << "; a time step too large for the contacts ([engine] time_step_safety, fire_max_step_factor)?";
  throw StageFailure(msg.str());
}

}  // namespace

bool after_step(const Scene& scene, const Engine& engine, const RunHooks& hooks) {
  const std::int64_t step = engine.state_without_pair_forces().step;
  if (step % equilibrium_check_interval == 0) check_not_diverged(scene, engine);
  if (hooks.history_row && step % scene.history_interval == 0) hooks.history_row(measure(engine.state()));
  if (hooks.restart_checkpoint && scene.checkpoint_interval > 0 && step % scene.checkpoint_interval == 0)
    hooks.restart_checkpoint(engine.state());
  return hooks.stop && hooks.stop(engine.state_without_pair_forces());
}

double mean_diameter(const Particles& p) {
  double d = 0;
  for (double r : p.radius) d += 2.0 * r;
  return d / static_cast<double>(p.size());
}

State generate_gas(const Scene& scene) {
  const auto& g = std::get<GenerateStage>(scene.stages.front());
  State state;
  std::mt19937_64 rng(scene.seed);
  place_gas(scene, state, rng, g.solid_fraction);
  state.rng_state = save_rng(rng);
  state.stage_index = 1;
  state.stage_step = 0;
  return state;
}

Engine make_engine(const Scene& scene, State state) {
  return Engine(scene.engine, std::move(state));
}

Engine engine_from_checkpoint(const Checkpoint& checkpoint, const std::string& path, double mu) {
  const Scene scene = parse_scene(checkpoint.meta.scene_text, path + ":/parameters/scene");
  Engine engine = make_engine(scene, checkpoint.state);
  if (mu > 0 && mu != checkpoint.state.friction) {
    engine.set_friction(mu);
    engine.initialise_forces();
  }
  return engine;
}

bool run_scene(const Scene& scene, Engine& engine, const RunHooks& hooks) {
  State& state = engine.mutable_state();
  while (state.stage_index < static_cast<std::int64_t>(scene.stages.size())) {
    const Stage& stage = scene.stages[static_cast<std::size_t>(state.stage_index)];
    const auto* compress = std::get_if<CompressStage>(&stage);
    const auto* triaxial = std::get_if<TriaxialStage>(&stage);
    StageReport report;
    report.kind = compress ? (compress->relax ? "relax" : "compress") : triaxial ? "triaxial" : "generate";
    const auto start = std::chrono::steady_clock::now();
    const std::int64_t first_step = state.step;
    const bool done = compress ? run_compress(scene, *compress, engine, hooks)
                      : triaxial ? run_triaxial(scene, *triaxial, engine, hooks, report)
                                 : true;
    report.steps = state.step - first_step;
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (hooks.stage_report && report.steps > 0) hooks.stage_report(report);
    if (!done) return false;
    // Counters move on before the stage's checkpoint, so resuming from it starts the next stage.
    ++state.stage_index;
    state.stage_step = 0;
    if (compress && hooks.stage_checkpoint && !compress->checkpoint.empty())
      hooks.stage_checkpoint(state, compress->checkpoint);
  }
  if (hooks.progress) hooks.progress(1.0, "done");
  return true;
}

}  // namespace dem
