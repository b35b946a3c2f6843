#pragma once
// DEM incremental probes (docs/probes.md): from a state, each of the six
// strain components is given a small increment through the cell's homogeneous deformation (so
// the affine part reaches every contact's normal and tangential spring exactly, forces.cpp), the
// packing is relaxed at fixed cell to a tolerance on the unbalanced force ratio, and the stress
// increment is taken. A zero-increment probe of the same number of steps from the same state is
// subtracted, so that the drift of a state not exactly in equilibrium does not enter A.
//
// Columns in the project's Voigt convention (libdem/core/voigt.hpp): order 11, 22, 33, 23, 13, 12;
// column m's unit strain has 1 on its diagonal entry, or 1/2 on both shear entries. An increment
// h of a shear column is therefore an engineering shear strain h (tensor strain h/2), and
// A_(ij)(m) = d sigma_ij / h: the same components A_ij(kl) libstiff's static solve returns.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "libdem/core/voigt.hpp"
#include "libdem/engine/engine.hpp"

namespace dem {

// The probes' names for the convention's column labels and components (voigt.hpp).
inline constexpr const auto& probe_column_names = voigt_names;
inline Vector6 voigt_of(const Mat3& t) { return voigt_of_symmetric_part(t); }

enum class ProbeDirection { loading, unloading };
ProbeDirection parse_probe_direction(const std::string& s);  // "loading" | "unloading"
std::string to_string(ProbeDirection d);

// Sign of column m's increment. Loading continues the triaxial path (axis 3 compressed, lateral
// axes free to extend): +11 +22 -33, and +23 +13 +12 (the shears have no preferred sense; positive
// engineering shear). Unloading reverses every one: -11 -22 +33 -23 -13 -12.
double probe_sign(ProbeDirection direction, int m);

// The unit strain of the unload-first step (ProbeSettings::unload_first): the triaxial path
// reversed isochorically, diag(-1/2, -1/2, +1) (axis 3 extended, the lateral axes compressed by
// half as much, so the volume and, to first order, the mean pressure do not change).
Mat3 unload_unit_strain();

struct ProbeSettings {
  ProbeDirection direction = ProbeDirection::loading;
  double strain = 1e-6;                // |increment| of each column
  std::int64_t strain_steps = 100;     // straining phase: the increment spread evenly over these steps
  double tolerance = 1e-7;             // relaxing phase: until the unbalanced force ratio is below this
  std::int64_t max_steps = 200000;     // cap on a probe's steps (straining + relaxing)
  std::int64_t check_interval = 10;    // steps between checks of the unbalanced force ratio
  bool subtract_drift = true;          // run the zero-increment probe and subtract it
  // Before probing, relax the start state at fixed cell to this factor times `tolerance`
  // (0: probe the state as given). With contacts at the Coulomb cap this matters: if the
  // state's own relaxation still makes them slip, they slip in the probe whatever its sign, and
  // an unloading probe measures the loading tangent (docs/probes.md).
  double prerelax_factor = 0.1;
  std::array<bool, 6> columns = {true, true, true, true, true, true};  // which columns to probe
  // Unloading only: before probing, take the state into the middle of a small unload-reload loop
  // (0: off). From the pre-relaxed state the cell is strained back along the path by
  // unload_first * unload_unit_strain() over `unload_steps` steps (through the contacts, as a
  // probe), relaxed, strained forward again by reload_fraction of that, and relaxed (both to
  // prerelax_factor * tolerance, or to tolerance if that factor is 0). The unload takes the
  // contacts that slid along the path off the Coulomb cap, but it makes others slide in the
  // unloading sense, and unloading probes would load those again; half-way back, both sets sit
  // inside the cone by ~ unload_first / 2 (docs/probes.md "Unload first").
  double unload_first = 0;
  double reload_fraction = 0.5;
  std::int64_t unload_steps = 1000;
};
// The CLI's default unload_first for unloading probes, as a multiple of the probe strain.
inline constexpr double default_unload_factor = 20;

// Contact states before and after a probe, pairs matched by particle pair. "At the cap" is
// |f_T| >= (1 - 1e-6) mu f_N: at rest on the cone the engine's sliding flag is set or not by
// round-off (the carried force is capped only if it exceeds mu f_N), so the flag alone cannot
// say whether a contact is still on the cone after relaxation; "slid" uses the flag at every step.
struct ContactChanges {
  std::int64_t contacts_before = 0, contacts_after = 0;  // overlap > 0
  std::int64_t at_cap_before = 0, at_cap_after = 0;
  std::int64_t slid = 0;             // flagged sliding at some step of the run
  std::int64_t started_sliding = 0;  // slid, and not at the cap before
  std::int64_t stopped_sliding = 0;  // at the cap before, touching and inside the cone after
  std::int64_t opened = 0;           // touching before, not after
  std::int64_t closed = 0;           // touching after, not before
};
// `slid`: particle-pair keys (pair_key) flagged sliding during the run, sorted, unique.
ContactChanges contact_changes(const State& before, const State& after, const std::vector<std::uint64_t>& slid = {});
std::uint64_t pair_key(std::int32_t i, std::int32_t j);

// mean |net force on a particle| / mean |contact force| (as Observables::unbalanced_force_ratio).
double unbalanced_force_ratio(const State& state);

// One run from the start state.
struct ProbeRun {
  std::int64_t steps = 0;            // straining + relaxing
  std::int64_t strain_steps = 0;
  bool converged = false;            // the unbalanced force ratio reached the tolerance within max_steps
  double unbalanced_force_ratio = 0; // at the end
  double seconds = 0;                // wall time
  Mat3 stress_change = Mat3::Zero(); // sigma_end - sigma_start (Love–Weber, all contacts), Pa
  ContactChanges changes;
  std::vector<std::uint64_t> slid_pairs;  // pair_key of every pair flagged sliding at some step, sorted
};

struct ProbeColumn {
  int column = 0;
  bool done = false;
  double increment = 0;                  // signed: probe_sign * strain
  ProbeRun run;
  Vector6 stress_change = Vector6::Zero();  // the probe's d sigma (Voigt)
  Vector6 drift = Vector6::Zero();          // the zero probe's d sigma after run.steps steps
};

struct ProbeResult {
  ProbeSettings settings;
  ProbeRun prerelaxation;              // from the given state (steps 0: none)
  ProbeRun unload, reload;             // with unload_first > 0: from the pre-relaxed state back, and
                                       // forward again to the state probed (straining + relaxing each)
  State start;                         // the state probed (after the pre-relaxation and unload-first)
  double friction = 0;                 // mu during the probes
  Matrix6 A = Matrix6::Zero();         // A_(ij)(m) = (d sigma - drift) / increment, Pa
  Matrix6 A_raw = Matrix6::Zero();     // d sigma / increment, drift not subtracted
  std::array<ProbeColumn, 6> columns{};
  ProbeRun zero;                       // the zero-increment probe (as long as the longest column)
  Mat3 stress = Mat3::Zero();          // at the start (after the pre-relaxation), Pa
  double pressure = 0;
  double unbalanced_force_ratio = 0;   // at the start
  std::int64_t n_particles = 0, n_contacts = 0, n_sliding = 0;  // at the start
  double seconds = 0;                  // all probes and the zero probe
  bool converged = true;               // every column reached the tolerance
};

// Called after each run: column 0-5, -1 for the zero probe, -2 for the pre-relaxation, -3 and -4
// for the unload and the reload of unload-first.
using ProbeProgress = std::function<void(int column, const ProbeRun& run)>;

// Probes from `start` (copied; not changed). Set the friction on `start` beforehand
// (Engine::set_friction + initialise_forces) for the mu = 1 case.
ProbeResult run_probes(const Engine& start, const ProbeSettings& settings, const ProbeProgress& progress = {});

}  // namespace dem
