#include "libdem/protocol/resume_check.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "libdem/engine/engine.hpp"
#include "libdem/protocol/stage_tools.hpp"

namespace dem {

namespace {

// A run takes ~1e5 steps; a counter this large was not counted but edited, and would overflow.
constexpr std::int64_t max_steps_counted = std::int64_t{1} << 50;
// Reduced positions drift slightly out of [0, 1) between neighbour builds, never by a cell.
constexpr double max_reduced_drift = 1.0;
// gamma/Phi0 between a star point reached and the strain of the state: relaxing there moves
// the lateral strains by a tiny fraction of this.
constexpr double star_strain_slack = 0.02;

struct Refusal {
  std::string where;
  [[noreturn]] void operator()(const std::string& field, const std::string& why) const {
    throw std::runtime_error(where + ": /parameters/restart/" + field + " " + why);
  }
};

// Shortest text that reads back to the same double: the message quotes the exact value.
std::string num(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

double shear_strain(const Mat3& e) { return -(e(2, 2) - 0.5 * (e(0, 0) + e(1, 1))) / 2.0; }

void check_counters(const State& s, const Scene& scene, const Refusal& refuse) {
  const auto n_stages = static_cast<std::int64_t>(scene.stages.size());
  if (s.stage_index < 1 || s.stage_index > n_stages)
    refuse("stage_index", "is " + std::to_string(s.stage_index) + ", out of range [1, " + std::to_string(n_stages) +
                              "] (the scene's stages after generate)");
  for (const auto& [field, v] : {std::pair<const char*, std::int64_t>{"step", s.step},
                                 {"stage_step", s.stage_step},
                                 {"fire/downhill_steps", s.fire.downhill_steps}})
    if (v > max_steps_counted)
      refuse(field, "is " + std::to_string(v) + ", beyond any run (limit 2^50 steps: edited?)");
  if (s.stage_step > s.step)
    refuse("stage_step", "is " + std::to_string(s.stage_step) + ", more than step " + std::to_string(s.step));
  if (s.stage_index == n_stages) return;  // finished
  const Stage& stage = scene.stages[static_cast<std::size_t>(s.stage_index)];
  const auto* t = std::get_if<TriaxialStage>(&stage);
  if (!t) {
    if (s.star_index != 0)
      refuse("star_index", "is " + std::to_string(s.star_index) + ", expected 0 outside a triaxial stage");
    return;
  }
  const auto n_star = static_cast<std::int64_t>(t->star_points.size());
  if (s.star_index < 0 || s.star_index > n_star)
    refuse("star_index", "is " + std::to_string(s.star_index) + ", out of range [0, " + std::to_string(n_star) + "]");
  if (s.stage_step == 0 && s.star_index == 0) return;  // the stage sets its strain up when it starts
  // The strain says which star points are behind: gamma has reached the last one written and not
  // gone past the next one.
  const double g = shear_strain(s.strain) / t->phi0;
  if (s.star_index > 0 && g < t->star_points[static_cast<std::size_t>(s.star_index - 1)] - star_strain_slack)
    refuse("star_index", "is " + std::to_string(s.star_index) + " but the strain gives gamma/Phi0 = " + num(g) +
                             ", before star point " + std::to_string(s.star_index - 1) + " (gamma/Phi0 = " +
                             num(t->star_points[static_cast<std::size_t>(s.star_index - 1)]) + ")");
  // Relaxing (not straining) means at star point star_index: gamma has reached it.
  if (s.star_index < n_star && s.servo.mode != shear_axially &&
      g < t->star_points[static_cast<std::size_t>(s.star_index)] - star_strain_slack)
    refuse("star_index", "is " + std::to_string(s.star_index) + " but the strain gives gamma/Phi0 = " + num(g) +
                             ", before star point " + std::to_string(s.star_index) + " (gamma/Phi0 = " +
                             num(t->star_points[static_cast<std::size_t>(s.star_index)]) +
                             ") where servo/mode says the stage relaxes");
  if (s.star_index < n_star && g > t->star_points[static_cast<std::size_t>(s.star_index)] + star_strain_slack)
    refuse("star_index", "is " + std::to_string(s.star_index) + " but the strain gives gamma/Phi0 = " + num(g) +
                             ", past star point " + std::to_string(s.star_index) + " (gamma/Phi0 = " +
                             num(t->star_points[static_cast<std::size_t>(s.star_index)]) + ")");
}

void check_particles(const State& s, const Scene& scene, const Refusal& refuse) {
  const Particles& p = s.particles;
  if (static_cast<std::int64_t>(p.size()) != scene.count)
    refuse("particles/radius", "has " + std::to_string(p.size()) + " rows, the scene's [particles] count is " +
                                   std::to_string(scene.count));
  const double R = 0.5 * scene.diameter, lo = R * (1 - scene.dispersity), hi = R * (1 + scene.dispersity);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double r = p.radius[k];
    if (!(r >= lo * (1 - 1e-12) && r <= hi * (1 + 1e-12)))
      refuse("particles/radius", "row " + std::to_string(k) + " is " + num(r) + " m, outside the scene's [" + num(lo) +
                                     ", " + num(hi) + "] m");
    // Re-derived as generate_gas derives them; a mass off by more than rounding would set
    // another time step (a mass of 1e-300 kg: dt ~ 1e-150 s, a run that never ends).
    const double m = scene.material.density * 4.0 / 3.0 * std::numbers::pi * std::pow(r, 3);
    if (!(std::abs(p.mass[k] - m) <= 1e-9 * m))
      refuse("particles/mass", "row " + std::to_string(k) + " is " + num(p.mass[k]) + " kg, expected " + num(m) +
                                   " kg (density x volume of its radius)");
    const double inertia = 0.4 * m * r * r;
    if (!(std::abs(p.inertia[k] - inertia) <= 1e-9 * inertia))
      refuse("particles/inertia", "row " + std::to_string(k) + " is " + num(p.inertia[k]) + " kg m2, expected " +
                                      num(inertia) + " kg m2 (2/5 m r^2)");
    for (int a = 0; a < 3; ++a) {
      if (!(p.position[k][a] >= -max_reduced_drift && p.position[k][a] <= 1 + max_reduced_drift))
        refuse("particles/position", "row " + std::to_string(k) + " has s" + std::to_string(a + 1) + " = " +
                                         num(p.position[k][a]) + ", not in or near the cell [0, 1)");
      if (std::abs(p.image[k][a]) >= (1 << 30))
        refuse("particles/image", "row " + std::to_string(k) + " is " + std::to_string(p.image[k][a]) +
                                      ": no particle crosses that many cells");
    }
  }
}

void check_fire(const State& s, const Scene& scene, const Refusal& refuse) {
  const FireParameters& f = scene.engine.fire;
  if (!(s.fire.alpha >= 0 && s.fire.alpha <= f.alpha_start))
    refuse("fire/alpha", "is " + num(s.fire.alpha) + ", out of FIRE's range [0, " + num(f.alpha_start) + "]");
  const double top = std::max(1.0, f.max_step_factor);
  if (!(s.fire.step_factor >= 0.1 && s.fire.step_factor <= top))
    refuse("fire/step_factor", "is " + num(s.fire.step_factor) + ", out of FIRE's range [0.1, " + num(top) + "]");
  if (s.fire.downhill_steps < 0)
    refuse("fire/downhill_steps", "is " + std::to_string(s.fire.downhill_steps) + ", expected >= 0");
}

}  // namespace

void check_restart_against_scene(const State& state, const Scene& scene, const std::string& where) {
  const Refusal refuse{where};
  check_counters(state, scene, refuse);
  check_particles(state, scene, refuse);
  check_fire(state, scene, refuse);
}

}  // namespace dem
