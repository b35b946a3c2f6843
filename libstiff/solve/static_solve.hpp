#pragma once
// The static solve of a contact network: rattlers out, K and the six strain loads assembled as
// exact Jacobians, floppy spins tethered, one factorisation for all six columns, then
// A = S_E - S_q K^-1 L and its diagnostics. Nothing here is silent: every fallback is reported.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "libstiff/network/floppy.hpp"
#include "libstiff/network/network.hpp"
#include "libstiff/linear/solvers.hpp"
#include "libstiff/tensor/transverse_isotropy.hpp"

namespace stiff {

enum class ContactMode { frozen, sliding };
enum class Direction { loading, unloading };
ContactMode parse_contact_mode(const std::string& s);  // "frozen" | "sliding"
Direction parse_direction(const std::string& s);       // "loading" | "unloading"
std::string to_string(ContactMode m);
std::string to_string(Direction d);

struct SolveOptions {
  ContactMode contacts = ContactMode::frozen;
  Direction direction = Direction::loading;
  bool geometric = true;
  bool consistent = false;  // active-set iteration per strain column (sliding only)
  Backend backend = Backend::automatic;
  IterativeOptions iterative;  // tolerance, cap and preconditioner of the iterative backends
  // Solves per column at most (a column also stops, unsettled, after 3 rounds whose violators were
  // not fewer than before: active_set.cpp).
  int max_active_set_iterations = 30;
  // --consistent: re-solve a column by GMRES on the previous factors (false: factorise anew each
  // time, the slower reference the benchmark compares with).
  bool resolve_on_factors = true;
  double probe_strain = 1e-6;  // amplitude at which opening contacts are counted
  // Sense of column m's increment in the consistency check (+1: +eps^(m), -1: -eps^(m)); A's
  // column is d sigma / d eps either way, only the active set it is the tangent of changes.
  std::array<double, 6> column_sign = {1, 1, 1, 1, 1, 1};
  // Told between the solve's phases (a rough fraction done, what comes next), for a progress line.
  std::function<void(double fraction, const std::string& phase)> progress;
};

// Whether the assumed slip states agree with the solved increment, for one strain column.
struct ColumnConsistency {
  int n_sliding_assumed = 0;
  int n_stop_sliding = 0;   // assumed sliding, negative plastic multiplier: would stick
  int n_start_sliding = 0;  // at the cap, assumed sticking, positive multiplier: would slide
  int n_opening = 0;        // f_N + probe_strain * d f_N < 0
  int iterations = 1;       // solves done for this column (> 1 with --consistent)
  int gmres_iterations = 0; // of the re-solves on the previous factors (--consistent)
  int factorisations = 0;   // re-solves that needed factors of their own (--consistent)
  bool converged = true;    // --consistent reached an active set with no violations
};

struct Timings {
  // checks: the residuals measured after the solve (backward error, untethered residual)
  double rattlers = 0, assembly = 0, floppy = 0, analyse = 0, factorise = 0, solve = 0, checks = 0, tensor = 0,
         total = 0;
};

struct StaticSolveResult {
  SolveOptions options;
  Matrix6 A = Matrix6::Zero();         // components A_(ij)(kl), Pa (tensor.hpp)
  Matrix6 A_affine = Matrix6::Zero();  // the same network, every particle following the strain
  Mat3 stress = Mat3::Zero();          // Love–Weber, active contacts, Pa
  double pressure = 0;
  std::size_t n_particles = 0, n_contacts = 0, n_rattlers = 0, n_active_contacts = 0, n_unknowns = 0;
  std::size_t n_sliding = 0;  // contacts at the cap treated as sliding (loading, sliding mode)
  int rattler_passes = 0;
  bool rotations = false;
  std::int32_t pinned_particle = -1;
  std::vector<FloppyMode> floppy_modes;  // local spin modes, tethered
  bool singular = false;      // K (after tethering local modes) numerically singular: tethered globally
  double global_tether = 0;   // the tether used then (added to every diagonal entry)
  bool defined = true;        // false: the load excites a floppy mode, A is not determined
  // Per strain column m, how much of A_mm rests on stiffnesses the network hardly has: k |x_m|^2 /
  // (V |A_mm|) (x_m the column's fluctuation, rotations as R_mean theta), the first-order change of
  // A_mm if a spring k were added to (tether_share: removed from) every unknown. tether_share is
  // that of the global tether (zero without one); soft_mode_share that of a spring of
  // soft_mode_stiffness = 1e-6 of the mean diagonal of K: large when the fluctuation lives in
  // modes that soft (docs/stiffness.md "Contacts, rattlers, floppy modes").
  std::array<double, 6> tether_share{};
  std::array<double, 6> soft_mode_share{};
  double soft_mode_stiffness = 0;  // N/m
  double residual = 0;        // backward error of the untethered system K x = L
  double asymmetry = 0;       // max |K - K^T| / max |K|
  double unbalanced_force_ratio = 0;  // mean |net force| / mean |contact force| over active particles
  double min_normal_stiffness = 0, max_normal_stiffness = 0;
  double bulk_reuss = 0;      // Reuss bound of the bulk modulus from the active contacts
  SolverReport solver;
  DofMap dofs;                     // numbering of the unknowns
  Eigen::MatrixXd fluctuations;    // dof x 6: the solved (u, theta) of each strain column, q = -K^-1 L
  std::array<ColumnConsistency, 6> consistency{};
  std::vector<std::string> warnings;
  Timings timings;
};

StaticSolveResult static_solve(const ContactNetwork& network, const SolveOptions& options);

// --consistent: how many GMRES iterations on a factorisation's factors cost what the factorisation
// did, from its flops and factor entries (active_set.cpp says how); 1000 when they are unknown.
int break_even_iterations(const SolverReport& factorised);

// Sliding unloading (not iterated) keeps every contact sticking, so its K, load and A are those
// of a solve already done with every contact sticking (frozen, same prestress terms) on the same
// network: this copies that solve and adds only the consistency counts of the network's contacts
// at the cap (its sliding flags, which may differ from the sticking solve's) for the unloading
// senses in `options`. Equal to static_solve(network, options) without a factorisation.
StaticSolveResult unloading_from_sticking(const StaticSolveResult& sticking, const ContactNetwork& network,
                                          const SolveOptions& options);

}  // namespace stiff
