#include "libdem/protocol/probe.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <utility>
#include <vector>

namespace dem {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct PairStatus {
  std::uint64_t key;
  bool at_cap;
};

// Touching pairs of a state, sorted by particle pair.
std::vector<PairStatus> touching_pairs(const State& s) {
  expect_pair_forces(s, "touching_pairs");
  std::vector<PairStatus> out;
  const PairForces& pf = s.pair_forces;
  for (std::size_t k = 0; k < pf.overlap.size(); ++k) {
    if (pf.overlap[k] <= 0.0) continue;
    const double f_T = (pf.force[k] - pf.normal_force[k] * pf.normal[k]).norm();
    const bool at_cap = s.friction > 0 && f_T >= (1.0 - 1e-6) * s.friction * pf.normal_force[k];
    out.push_back({pair_key(s.pairs.first[k], s.pairs.second[k]), at_cap});
  }
  std::sort(out.begin(), out.end(), [](const PairStatus& a, const PairStatus& b) { return a.key < b.key; });
  return out;
}

// Adds the keys of the pairs flagged sliding in the last step.
void collect_sliding(const State& s, std::vector<std::uint64_t>& keys) {
  if (s.history.empty()) return;
  for (std::size_t k = 0; k < s.history.sliding.size(); ++k)
    if (s.history.sliding[k]) keys.push_back(pair_key(s.pairs.first[k], s.pairs.second[k]));
  if (keys.size() > 4 * s.pairs.size() + 1024) {  // keep it bounded on long runs
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  }
}

// One step, with the sliding pairs collected.
void step(Engine& engine, const Mat3& L, std::vector<std::uint64_t>& slid) {
  engine.step(L);
  collect_sliding(engine.state_without_pair_forces(), slid);
}

void validate(const ProbeSettings& s) {
  if (!(s.strain > 0)) throw std::invalid_argument("probe: strain size must be > 0, got " + std::to_string(s.strain));
  if (s.strain_steps < 1)
    throw std::invalid_argument("probe: straining steps must be >= 1, got " + std::to_string(s.strain_steps));
  if (!(s.tolerance > 0))
    throw std::invalid_argument("probe: tolerance must be > 0, got " + std::to_string(s.tolerance));
  if (s.max_steps < s.strain_steps)
    throw std::invalid_argument("probe: max steps (" + std::to_string(s.max_steps) +
                                ") must be at least the straining steps (" + std::to_string(s.strain_steps) + ")");
  if (!(s.prerelax_factor >= 0))
    throw std::invalid_argument("probe: pre-relaxation factor must be >= 0, got " + std::to_string(s.prerelax_factor));
  if (s.check_interval < 1)
    throw std::invalid_argument("probe: check interval must be >= 1, got " + std::to_string(s.check_interval));
  if (!(s.unload_first >= 0))
    throw std::invalid_argument("probe: unload-first strain must be >= 0, got " + std::to_string(s.unload_first));
  if (s.unload_first > 0 && s.direction != ProbeDirection::unloading)
    throw std::invalid_argument("probe: unload-first (" + std::to_string(s.unload_first) +
                                ") reverses the path before unloading probes; it needs direction unloading");
  if (s.unload_first > 0 && s.unload_steps < 1)
    throw std::invalid_argument("probe: unload-first steps must be >= 1, got " + std::to_string(s.unload_steps));
  if (!(s.reload_fraction >= 0 && s.reload_fraction < 1))
    throw std::invalid_argument("probe: reload fraction must be in [0, 1), got " + std::to_string(s.reload_fraction));
}

// Steps at fixed cell (L = 0, so H is bitwise unchanged) until the unbalanced force ratio is at
// most `tolerance`, checked every check_interval steps, or `max_steps` in all have been done.
void relax(Engine& engine, double tolerance, std::int64_t max_steps, std::int64_t check_interval, ProbeRun& r,
           std::vector<std::uint64_t>& slid) {
  r.unbalanced_force_ratio = unbalanced_force_ratio(engine.state());
  while (r.unbalanced_force_ratio > tolerance && r.steps < max_steps) {
    const std::int64_t n = std::min(check_interval, max_steps - r.steps);
    for (std::int64_t k = 0; k < n; ++k) step(engine, Mat3::Zero(), slid);
    r.steps += n;
    r.unbalanced_force_ratio = unbalanced_force_ratio(engine.state());
  }
  r.converged = r.unbalanced_force_ratio <= tolerance;
}

void finish(const State& before, const Mat3& stress0, const Engine& engine, std::vector<std::uint64_t>& slid,
            Clock::time_point t0, ProbeRun& r) {
  std::sort(slid.begin(), slid.end());
  slid.erase(std::unique(slid.begin(), slid.end()), slid.end());
  r.stress_change = engine.stress() - stress0;
  r.changes = contact_changes(before, engine.state(), slid);
  r.slid_pairs = slid;
  r.seconds = since(t0);
}

// One probe: `strain_steps` steps of the velocity gradient that takes the cell through
// `increment` * E in equal per-step increments, then relaxation at fixed cell to `tolerance`
// (`max_steps` in all).
ProbeRun run_one(Engine& engine, const Mat3& E, double increment, std::int64_t strain_steps, double tolerance,
                 std::int64_t max_steps, std::int64_t check_interval) {
  const auto t0 = Clock::now();
  const State before = engine.state();
  const Mat3 stress0 = engine.stress();
  ProbeRun r;
  std::vector<std::uint64_t> slid;
  const Mat3 per_step = (increment / static_cast<double>(strain_steps)) * E;
  for (std::int64_t k = 0; k < strain_steps; ++k) step(engine, Mat3(per_step / engine.state_without_pair_forces().time_step), slid);
  r.steps = r.strain_steps = strain_steps;
  relax(engine, tolerance, std::max(max_steps, strain_steps), check_interval, r, slid);
  finish(before, stress0, engine, slid, t0, r);
  return r;
}

}  // namespace

Mat3 unload_unit_strain() { return Vec3(-0.5, -0.5, 1.0).asDiagonal(); }

ProbeDirection parse_probe_direction(const std::string& s) {
  if (s == "loading") return ProbeDirection::loading;
  if (s == "unloading") return ProbeDirection::unloading;
  throw std::invalid_argument("probe direction must be loading or unloading, got '" + s + "'");
}

std::string to_string(ProbeDirection d) { return d == ProbeDirection::loading ? "loading" : "unloading"; }

double probe_sign(ProbeDirection direction, int m) {
  const double loading = m == 2 ? -1.0 : 1.0;
  return direction == ProbeDirection::loading ? loading : -loading;
}

std::uint64_t pair_key(std::int32_t i, std::int32_t j) {
  const auto a = static_cast<std::uint64_t>(std::min(i, j)), b = static_cast<std::uint64_t>(std::max(i, j));
  return (a << 32) | b;
}

ContactChanges contact_changes(const State& before, const State& after, const std::vector<std::uint64_t>& slid) {
  const std::vector<PairStatus> a = touching_pairs(before), b = touching_pairs(after);
  ContactChanges c;
  c.contacts_before = static_cast<std::int64_t>(a.size());
  c.contacts_after = static_cast<std::int64_t>(b.size());
  c.slid = static_cast<std::int64_t>(slid.size());
  for (const auto& p : a) c.at_cap_before += p.at_cap;
  for (const auto& p : b) c.at_cap_after += p.at_cap;
  for (std::uint64_t key : slid) {
    const auto it = std::lower_bound(a.begin(), a.end(), key, [](const PairStatus& p, std::uint64_t k) { return p.key < k; });
    c.started_sliding += it == a.end() || it->key != key || !it->at_cap;
  }
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i].key < b[j].key)) {
      ++c.opened;
      ++i;
    } else if (i == a.size() || b[j].key < a[i].key) {
      ++c.closed;
      ++j;
    } else {
      c.stopped_sliding += a[i].at_cap && !b[j].at_cap;
      ++i;
      ++j;
    }
  }
  return c;
}

double unbalanced_force_ratio(const State& state) {
  expect_pair_forces(state, "unbalanced_force_ratio");
  const Particles& p = state.particles;
  const PairForces& pf = state.pair_forces;
  double sum_contact = 0, sum_net = 0;
  std::int64_t n_contacts = 0;
  for (std::size_t k = 0; k < pf.overlap.size(); ++k)
    if (pf.overlap[k] > 0.0) {
      sum_contact += pf.force[k].norm();
      ++n_contacts;
    }
  for (const Vec3& f : p.force) sum_net += f.norm();
  if (n_contacts == 0 || p.size() == 0) return 0.0;
  return (sum_net / static_cast<double>(p.size())) / (sum_contact / static_cast<double>(n_contacts));
}

ProbeResult run_probes(const Engine& start, const ProbeSettings& settings, const ProbeProgress& progress) {
  validate(settings);
  const auto t0 = Clock::now();
  ProbeResult out;
  out.settings = settings;
  Engine base = start;
  if (settings.prerelax_factor > 0) {
    const auto tr = Clock::now();
    std::vector<std::uint64_t> slid;
    relax(base, settings.prerelax_factor * settings.tolerance, settings.max_steps, settings.check_interval,
          out.prerelaxation, slid);
    finish(start.state(), start.stress(), base, slid, tr, out.prerelaxation);
    if (progress) progress(-2, out.prerelaxation);
  }
  if (settings.unload_first > 0) {
    // From the pre-relaxed state (the contacts at the cap are those the path left there): back
    // along the path by unload_first, then forward again by reload_fraction of it, each relaxed
    // as tightly as the pre-relaxation.
    const double tolerance = (settings.prerelax_factor > 0 ? settings.prerelax_factor : 1.0) * settings.tolerance;
    const std::int64_t cap = settings.unload_steps + settings.max_steps;
    out.unload = run_one(base, unload_unit_strain(), settings.unload_first, settings.unload_steps, tolerance, cap,
                         settings.check_interval);
    if (progress) progress(-3, out.unload);
    if (settings.reload_fraction > 0) {
      out.reload = run_one(base, unload_unit_strain(), -settings.reload_fraction * settings.unload_first,
                           settings.unload_steps, tolerance, cap, settings.check_interval);
      if (progress) progress(-4, out.reload);
    }
  }
  out.start = base.state();
  out.friction = base.state().friction;
  out.stress = base.stress();
  out.pressure = -out.stress.trace() / 3.0;
  out.unbalanced_force_ratio = unbalanced_force_ratio(base.state());
  out.n_particles = static_cast<std::int64_t>(base.state().particles.size());
  const ContactChanges here = contact_changes(base.state(), base.state());
  out.n_contacts = here.contacts_before;
  out.n_sliding = here.at_cap_before;

  std::int64_t longest = 0;
  for (int m = 0; m < 6; ++m) {
    ProbeColumn& c = out.columns[static_cast<std::size_t>(m)];
    c.column = m;
    if (!settings.columns[static_cast<std::size_t>(m)]) continue;
    Engine engine = base;
    c.increment = probe_sign(settings.direction, m) * settings.strain;
    c.run = run_one(engine, unit_strain(m), c.increment, settings.strain_steps, settings.tolerance,
                    settings.max_steps, settings.check_interval);
    c.stress_change = voigt_of_symmetric_part(c.run.stress_change);
    c.done = true;
    out.converged = out.converged && c.run.converged;
    longest = std::max(longest, c.run.steps);
    if (progress) progress(m, c.run);
  }

  // The zero-increment probe: the same protocol with no strain, run once as long as the
  // longest column, its stress recorded after every step so that each column subtracts the
  // drift after exactly its own number of steps.
  if (settings.subtract_drift && longest > 0) {
    const auto tz = Clock::now();
    Engine engine = base;
    const Mat3 stress0 = engine.stress();
    std::vector<Mat3> stress_after(static_cast<std::size_t>(longest) + 1, stress0);
    std::vector<std::uint64_t> slid;
    for (std::int64_t k = 1; k <= longest; ++k) {
      step(engine, Mat3::Zero(), slid);
      stress_after[static_cast<std::size_t>(k)] = engine.stress();
    }
    out.zero.steps = longest;
    out.zero.unbalanced_force_ratio = unbalanced_force_ratio(engine.state());
    out.zero.converged = out.zero.unbalanced_force_ratio <= settings.tolerance;
    finish(base.state(), stress0, engine, slid, tz, out.zero);
    for (auto& c : out.columns)
      if (c.done) c.drift = voigt_of_symmetric_part(stress_after[static_cast<std::size_t>(c.run.steps)] - stress0);
    if (progress) progress(-1, out.zero);
  }

  for (const auto& c : out.columns) {
    if (!c.done) continue;
    out.A_raw.col(c.column) = c.stress_change / c.increment;
    out.A.col(c.column) = (c.stress_change - c.drift) / c.increment;
  }
  out.seconds = since(t0);
  return out;
}

}  // namespace dem
