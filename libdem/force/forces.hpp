#pragma once
// The force routine: every pair of the Verlet list evaluated by the contact law over one
// increment, then a fixed-order gather into net force and torque per particle (bitwise the same
// for any thread count). The DEM step calls it with the increment dt * (velocity, angular
// velocity); libstiff's finite-difference tests call it (through apply_increment) with a chosen
// displacement, so the static solve differentiates exactly what the DEM integrates.
#include <memory>
#include <vector>

#include "libdem/contact/contact_law.hpp"
#include "libdem/core/state.hpp"

namespace dem {

struct ForceSummary {
  double max_normal_stiffness = 0;      // largest K_N, N/m (sets the time step)
  double max_tangential_stiffness = 0;  // largest K_T, N/m
  Mat3 stress = Mat3::Zero();           // Love–Weber contact stress, Pa, tension positive
  std::int64_t skipped_packs = 0;       // idle packs of the sweep not evaluated (skip_idle)
};

// Scratch memory of the force routine, kept between calls so that a step allocates nothing. It
// carries nothing from one call to the next, except the particle records a caller wrote into it
// and flagged current (grain_written, the engine's drift): any workspace, fresh or reused, gives
// the same result. What it holds is the force routine's own (libdem/force/workspace.hpp); a
// caller steers it through the functions below.
class ForceWorkspace {
 public:
  ForceWorkspace();
  ~ForceWorkspace();
  ForceWorkspace(const ForceWorkspace&);
  ForceWorkspace& operator=(const ForceWorkspace&);
  ForceWorkspace(ForceWorkspace&&);
  ForceWorkspace& operator=(ForceWorkspace&&);

  // The particle records (grain_records) hold the particles as they are now: the next
  // evaluation uses them as they are, once. grain_outdated: they no longer do.
  void grain_written();
  void grain_outdated();
  // For a caller that changes the pair list or moves particles behind the routine's back: what
  // is kept from one evaluation to the next for this list and these positions is dropped.
  void forget_pairs();
  // Idle packs skipped, for a caller that bounds the motion between evaluations: while on, the
  // caller widens the gap budget after each motion by at least the largest change of any listed
  // pair's surface gap. Turning it off forgets every pack. Skipping changes no result, only the
  // work.
  void skip_idle_packs(bool on);
  void widen_gap_budget(double gap_change);
  // While on, the wall time of the pair sweep and of the gather (with any half-kick in it) is
  // added up at each evaluation (a benchmark's breakdown; two clock reads each).
  void time_phases(bool on);
  double sweep_seconds() const;
  double gather_seconds() const;

  struct Contents;  // libdem/force/workspace.hpp: for the force routine only
  Contents& contents() { return *contents_; }
  const Contents& contents() const { return *contents_; }

 private:
  std::unique_ptr<Contents> contents_;
};

// The sweep's per-particle records, sized for n particles (grain_stride(friction) doubles each:
// s, R, then with friction v, 0, w, 0 x 5): for a caller that moves the particles and can write
// them on the way (then workspace.grain_written()).
inline int grain_stride(bool friction) { return friction ? 16 : 4; }
double* grain_records(ForceWorkspace& workspace, std::size_t n, bool friction);

// Positions and cell in `state` are those at the END of the increment; the motion over the
// increment is dt * particles.velocity (Cartesian, fluctuation part), dt * angular_velocity, and
// cell_increment = H_end - H_start. Advances state.history, fills state.pair_forces,
// particles.force and particles.torque. With law.friction == 0 (no history) no tangential force
// is computed and no torque is written.
ForceSummary evaluate_forces(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                             State& state);
// Whether an evaluation fills state.pair_forces. With friction the DEM step does not need them
// (the gather reads its own per-pair record): `deferred` leaves state.pair_forces empty, and
// fill_pair_forces computes them later, when something reads them (Engine::state()). Without
// friction they are always filled (the gather reads the pair forces).
enum class PairForceOutput { filled, deferred };

// The same with caller-owned scratch memory (the engine keeps one across steps). With
// kick_factor (half_dt / m, half_dt / I per particle) the routine also does the DEM step's second
// undamped half-kick, v += kick_factor[2 a] F and with friction w += kick_factor[2 a + 1] T, as
// each particle's sums are complete, which saves the step a pass over the particles. Not for
// spins without friction (they get no new torque): std::logic_error.
ForceSummary evaluate_forces(const HertzMindlin& law, const Mat3& cell_increment, double dt,
                             State& state, ForceWorkspace& workspace,
                             PairForceOutput output = PairForceOutput::filled,
                             const double* kick_factor = nullptr);

// state.pair_forces from the current positions and tangential history: bitwise what the last
// evaluate_forces would have stored (the history it left holds each touching pair's f_T, and
// F = f_N n + f_T). The state must be the one that evaluation left (positions unchanged since).
void fill_pair_forces(const HertzMindlin& law, State& state, ForceWorkspace& workspace);

// The instruction set of the pair sweep (libdem/force/pair_sweep.hpp). By default the widest this CPU
// has, or GRANSTIFF_FORCE_KERNEL=scalar|avx2|avx512 from the environment. Every kernel computes
// bitwise the same forces, history and stress; only the speed differs. Not to be changed while
// a force evaluation runs.
enum class ForceKernel { scalar, avx2, avx512 };
bool force_kernel_supported(ForceKernel k);
const char* force_kernel_name(ForceKernel k);
ForceKernel force_kernel();
void select_force_kernel(ForceKernel k);  // throws std::runtime_error if the CPU lacks it

// How the force routine's loops share the blocks of pair_block particles among `threads`
// threads (those in the pair list of `state`): thread t's run is blocks [run[t], run[t + 1]),
// with about equal numbers of pairs. The engine's drift shares them so too, so that each
// thread moves the particles whose pairs it sweeps and whose sums it gathers. Kept in the
// workspace while the list stands (ForceWorkspace::partition).
const std::vector<std::int64_t>& thread_blocks(const State& state, ForceWorkspace& workspace, int threads);

// Love–Weber stress of the last evaluation, summed exactly as evaluate_forces sums it.
Mat3 contact_stress(const State& state);

// A quasi-static increment from `state`: particle translations u (Cartesian, m), rotations theta
// (rad; ignored without friction), and a homogeneous displacement gradient E applied to the cell
// (H -> (I + E) H). Returns the state after one evaluation of the force routine: its
// particles.force / torque are the residual whose Jacobian libstiff assembles.
State apply_increment(const State& state, const HertzMindlin& law, const std::vector<Vec3>& u,
                      const std::vector<Vec3>& theta, const Mat3& E);

}  // namespace dem
