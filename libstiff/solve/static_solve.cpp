#include "libstiff/solve/static_solve.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

#include "libstiff/assembly/assembly.hpp"
#include "libstiff/network/rattlers.hpp"
#include "libstiff/solve/stopwatch.hpp"
#include "libstiff/tensor/tensor.hpp"
#include "libstiff/tensor/voigt.hpp"

namespace stiff {

namespace {

// Below this the backend's reciprocal condition estimate means "numerically singular".
constexpr double singular_rcond = 1e-13;
// Tether for a globally singular K, relative to its largest diagonal entry.
constexpr double tether_scale = 1e-9;
// Relative residual of the untethered system above which the load excites a floppy mode.
constexpr double excitation_residual = 1e-6;
// A plastic multiplier rate within this fraction of K_T |dl| of zero is a tie: either slip state
// agrees with the increment. It must exceed the solve's forward error (about 1e-16 / rcond):
// with 1e-10 a contact whose sticking increment lies on the cone to 1e-7 (a near-floppy particle,
// rcond ~1e-7 with the prestress terms) flipped between its two states for ever.
constexpr double consistency_tie = 1e-6;

struct ColumnsSolved {
  Assembly assembly;
  Eigen::MatrixXd X;  // K X = L, so q = -X
  std::vector<FloppyMode> modes;
  SolverReport report;
  bool singular = false;
  double tether = 0;
  double residual = 0;  // max over columns ||K x - L|| / ||L|| of the untethered K
  double solver_residual = 0;  // the same of the tethered system: what an iterative solve leaves
  bool converged = true;       // the iterative solver reached its tolerance
  std::vector<std::string> warnings;
};

std::string sci(double v) {
  std::ostringstream s;
  s.precision(3);
  s << std::scientific << v;
  return s.str();
}

// Eigen 3.4's SparseMatrix has no move assignment: K is swapped across, not copied.
void move_assembly(Assembly& from, Assembly& to) {
  SparseMatrix K;
  K.swap(from.K);
  to = std::move(from);
  to.K.swap(K);
}

// K X = L as the solver sees it: local spin modes tethered, rotations measured in lengths.
struct System {
  Assembly assembly;
  std::vector<FloppyMode> modes;
  SparseMatrix K_solve;   // D (K + tethers) D
  Eigen::VectorXd D;      // 1 on translations, 1 / R_mean on rotations
  Eigen::MatrixXd L_scaled;
  double mean_radius = 0;
  IterativeOptions iopt;  // with the particles' blocks for block Jacobi
  bool iterative = false;
};

System prepare_system(const ContactNetwork& net, const DofMap& dofs, const RattlerRemoval& rattlers,
                      const std::vector<ContactState>& states, const SolveOptions& opt, Timings& t) {
  auto t0 = Clock::now();
  AssemblyOptions aopt;
  aopt.geometric = opt.geometric;
  aopt.contact_state = states;
  aopt.contact_active = rattlers.active_contact;
  System sys;
  {
    Assembly assembled = assemble(net, dofs, aopt);
    move_assembly(assembled, sys.assembly);
  }
  t.assembly += seconds_since(t0);

  t0 = Clock::now();
  const SparseMatrix& K = sys.assembly.K;
  sys.iterative = is_iterative(opt.backend);
  if (sys.iterative) {
    // A strain column whose load cancels to round-off (a lattice that relaxes affinely by symmetry)
    // is zero: an iteration to a relative residual would chase that noise along the floppy modes
    // for ever, where a direct solve returns noise / K, i.e. nothing. The scale is the load
    // before the contacts' contributions cancel: sqrt(sum_c (K_N |l|)^2).
    double gross = 0;
    for (std::size_t c = 0; c < net.n_contacts(); ++c)
      if (rattlers.active_contact[c]) gross += std::pow(net.normal_stiffness[c] * net.branch[c].norm(), 2);
    gross = std::sqrt(gross);
    for (int m = 0; m < sys.assembly.load.cols(); ++m)
      if (sys.assembly.load.col(m).norm() <= 1e-13 * gross) sys.assembly.load.col(m).setZero();
  }
  const Eigen::MatrixXd& L = sys.assembly.load;
  // Rotations are measured in lengths (R_mean theta) for the floppy-mode search and the
  // factorisation, so that K's entries share one unit: otherwise the pivots differ by (R/1 m)^2
  // and every condition estimate would be dominated by the choice of units. The symmetric
  // scaling D K D keeps K's symmetry.
  for (double r : net.radius) sys.mean_radius += r;
  sys.mean_radius /= static_cast<double>(net.n_particles());
  sys.modes = find_spin_modes(K, L, dofs, sys.mean_radius);
  sys.K_solve = K;
  if (!sys.modes.empty()) tether_spin_modes(sys.K_solve, dofs, sys.modes, sys.mean_radius);
  t.floppy += seconds_since(t0);

  sys.D = Eigen::VectorXd::Ones(K.rows());
  if (dofs.rotations)
    for (std::size_t p = 0; p < dofs.rotation.size(); ++p)
      if (dofs.rotation[p] >= 0) sys.D.segment<3>(dofs.rotation[p]).setConstant(1.0 / sys.mean_radius);
  if (dofs.rotations)  // D K D, in place
    for (int c = 0; c < sys.K_solve.outerSize(); ++c)
      for (SparseMatrix::InnerIterator it(sys.K_solve, c); it; ++it) it.valueRef() *= sys.D[it.row()] * sys.D[c];
  sys.L_scaled = sys.D.asDiagonal() * L;
  // Block Jacobi works on each particle's unknowns together.
  sys.iopt = opt.iterative;
  if (sys.iopt.block_starts.empty())
    for (std::size_t p = 0; p < dofs.translation.size(); ++p) {
      const std::int32_t first = dofs.translation[p] >= 0 ? dofs.translation[p] : dofs.rotation[p];
      if (first >= 0) sys.iopt.block_starts.push_back(first);
    }
  return sys;
}

// The checks after a solve of the columns `cols` of sys (x: the scaled solution of those
// columns): tethers' forces, the untethered residual, the solver's own residual.
void check_solution(const DofMap& dofs, const System& sys, const std::vector<int>& cols, const Eigen::MatrixXd& x,
                    bool inexact, ColumnsSolved& out) {
  const SparseMatrix& K = sys.assembly.K;
  Eigen::MatrixXd L(K.rows(), static_cast<Eigen::Index>(cols.size())), L_scaled(L.rows(), L.cols());
  for (std::size_t k = 0; k < cols.size(); ++k) {
    L.col(k) = sys.assembly.load.col(cols[k]);
    L_scaled.col(k) = sys.L_scaled.col(cols[k]);
  }
  const Eigen::MatrixXd X = sys.D.asDiagonal() * x;
  // An inexact solve leaves a residual r on the tethered system; the force a tether carries is
  // then uncertain by |v . r| (exactly that for a symmetric K), which must not read as excitation.
  Eigen::MatrixXd tethered_residual;
  if (inexact) tethered_residual = sys.K_solve * x - L_scaled;
  if (!out.modes.empty())
    measure_mode_excitation(out.modes, dofs, X, L, sys.mean_radius, inexact ? &tethered_residual : nullptr);
  // The answer is that of the untethered network only if the load lies in K's range.
  const Eigen::MatrixXd r = K * X - L;
  for (int c = 0; c < L.cols(); ++c) {
    const double ln = L.col(c).norm();
    const double rn = r.col(c).norm();
    if (ln > 0) out.residual = std::max(out.residual, rn / ln);
    else if (rn > 0) out.residual = std::max(out.residual, rn / (K.norm() * X.col(c).norm()));
  }
  if (!std::isfinite(out.residual)) out.residual = INFINITY;
  // The part of that residual the solver itself leaves (the tethered system's, in the same
  // units): an iterative solve to a loose tolerance is not an excited floppy mode.
  if (inexact && x.allFinite()) {
    const Eigen::MatrixXd r_solver = sys.D.cwiseInverse().asDiagonal() * tethered_residual;
    for (int c = 0; c < L.cols(); ++c)
      if (L.col(c).norm() > 0) out.solver_residual = std::max(out.solver_residual, r_solver.col(c).norm() / L.col(c).norm());
  }
}

// All six columns of sys, directly (or iteratively with an iterative backend). `keep` receives
// the LU (or Cholesky) factors when a direct backend solved the system.
ColumnsSolved solve_columns(System& sys, const DofMap& dofs, const SolveOptions& opt, Timings& t,
                            std::shared_ptr<const Factor>* keep = nullptr) {
  ColumnsSolved out;
  out.modes = sys.modes;
  const SparseMatrix& K_solve = sys.K_solve;
  const Eigen::MatrixXd& L_scaled = sys.L_scaled;
  const bool iterative = sys.iterative;
  const bool symmetric = sys.assembly.symmetric;
  const IterativeOptions& iopt = sys.iopt;
  Solution s = solve(K_solve, L_scaled, opt.backend, symmetric, iopt, keep);
  auto numerically_singular = [](const SolverReport& r) {
    return r.failed || (std::isfinite(r.rcond) && r.rcond < singular_rcond) || !std::isfinite(r.residual);
  };
  auto add_times = [&](const SolverReport& r) {
    t.analyse += r.analyse_seconds;
    t.factorise += r.factorise_seconds;
    t.solve += r.solve_seconds;
    t.checks += r.check_seconds;
  };
  add_times(s.report);
  if (numerically_singular(s.report)) {
    if (keep) keep->reset();
    out.warnings.push_back(s.report.failed ? s.report.problem
                                           : "K is numerically singular (" + s.report.backend + " rcond " +
                                                 sci(s.report.rcond) + ")");
    // A symmetric K that CHOLMOD refuses may be indefinite but regular (prestress can make a
    // network unstable): LU answers that; a truly singular one is tethered below.
    const Backend lu_backend = opt.backend == Backend::umfpack ? Backend::umfpack : Backend::mumps;
    if (s.report.backend != "umfpack" && s.report.backend != "mumps" && !iterative) {
      Solution lu = solve(K_solve, L_scaled, lu_backend, false, {}, keep);
      add_times(lu.report);
      if (!numerically_singular(lu.report)) {
        out.warnings.push_back("solved by " + lu.report.backend + " LU instead: K is regular but not positive definite "
                               "(an unstable network, or negative prestress stiffness)");
        s = lu;
      } else if (keep) {
        keep->reset();
      }
    }
    if (numerically_singular(s.report)) {
      double dmax = 0;
      for (int k = 0; k < K_solve.rows(); ++k) dmax = std::max(dmax, std::abs(K_solve.coeff(k, k)));
      out.tether = tether_scale * dmax;
      SparseMatrix I(K_solve.rows(), K_solve.cols());
      I.setIdentity();
      const SparseMatrix K_tethered = K_solve + out.tether * I;
      // An iterative backend stays iterative: the tether is what makes its system regular.
      s = iterative ? solve(K_tethered, L_scaled, opt.backend, symmetric, iopt)
                    : solve(K_tethered, L_scaled, lu_backend, false, {}, keep);
      add_times(s.report);
      out.singular = true;
      out.warnings.push_back("K is singular beyond the local spin modes (collective floppy modes): solved with a "
                             "tether of " + sci(out.tether) + " N/m on every unknown");
    }
  }
  if (iterative && !s.report.converged)
    out.warnings.push_back("the iterative solver (" + s.report.backend + ", " + s.report.preconditioner +
                           ") did not reach the tolerance " + sci(s.report.tolerance) + " within " +
                           std::to_string(s.report.max_iterations) + " iterations (relative residual " +
                           sci(s.report.relative_residual) + "): A is not determined to that tolerance");
  out.report = s.report;
  const auto t_check = Clock::now();
  out.X = sys.D.asDiagonal() * s.x;
  check_solution(dofs, sys, {0, 1, 2, 3, 4, 5}, s.x, iterative, out);
  out.converged = !iterative || s.report.converged;
  t.checks += seconds_since(t_check);
  move_assembly(sys.assembly, out.assembly);
  return out;
}

// Re-solves of columns on nearby factors: to this relative residual (scaled system). GMRES
// stops when its iterations have cost what a new factorisation would (then one is made: a
// re-solve costs at most twice the factorisation it may save), within these bounds.
constexpr double resolve_tolerance = 1e-12;
constexpr int resolve_min_iterations = 20, resolve_max_iterations = 1000;
constexpr int resolve_restart = 100;

// Column ms[k] of *systems[k] by GMRES on the factors of a nearby system, from guesses[k] (scaled
// units), all in lockstep. A column that does not converge is returned unconverged with its system
// left as it was, for a direct solve.
std::vector<ColumnsSolved> resolve_columns(const std::vector<System*>& systems, const DofMap& dofs,
                                           const std::vector<int>& ms, const std::vector<Eigen::VectorXd>& guesses,
                                           const Factor& base, const std::vector<int>& max_iterations, Timings& t) {
  std::vector<NearbySystem> near(systems.size());
  for (std::size_t k = 0; k < systems.size(); ++k)
    near[k] = {&systems[k]->K_solve, systems[k]->L_scaled.col(ms[k]), guesses[k], max_iterations[k]};
  const std::vector<Solution> s = solve_near(near, base, resolve_tolerance, resolve_restart);
  std::vector<ColumnsSolved> out(systems.size());
  for (std::size_t k = 0; k < systems.size(); ++k) {
    System& sys = *systems[k];
    t.solve += s[k].report.solve_seconds;
    out[k].modes = sys.modes;
    out[k].report = s[k].report;
    out[k].converged = s[k].report.converged;
    if (!out[k].converged) continue;
    const auto t_check = Clock::now();
    out[k].X = Eigen::MatrixXd::Zero(sys.K_solve.rows(), 6);
    out[k].X.col(ms[k]) = sys.D.cwiseProduct(s[k].x);
    check_solution(dofs, sys, {ms[k]}, s[k].x, true, out[k]);
    t.checks += seconds_since(t_check);
    move_assembly(sys.assembly, out[k].assembly);
  }
  return out;
}

struct Motion {
  Vec3 dl, theta_i, theta_j;
};

Motion contact_motion(const ContactNetwork& net, const DofMap& dofs, std::size_t c, const Eigen::VectorXd& q,
                      const Mat3& E) {
  auto u = [&](std::int32_t p) { return dofs.translation[p] >= 0 ? Vec3(q.segment<3>(dofs.translation[p])) : Vec3::Zero(); };
  auto th = [&](std::int32_t p) { return dofs.rotation[p] >= 0 ? Vec3(q.segment<3>(dofs.rotation[p])) : Vec3::Zero(); };
  const std::int32_t i = net.first[c], j = net.second[c];
  return {E * net.branch[c] + u(j) - u(i), th(i), th(j)};
}

// Plastic multiplier rates of the candidates (contacts at the cap) for column m's increment,
// and the consistency counts against the assumed states.
ColumnConsistency check_column(const ContactNetwork& net, const DofMap& dofs, const RattlerRemoval& rattlers,
                               const std::vector<std::uint8_t>& candidate, const std::vector<ContactState>& states,
                               const Eigen::VectorXd& q, int m, double probe_strain, double sign,
                               std::vector<std::size_t>* violators) {
  ColumnConsistency cc;
  const Mat3 E = unit_strain(m);
  for (std::size_t c = 0; c < net.n_contacts(); ++c) {
    if (!rattlers.active_contact[c]) continue;
    const Motion mo = contact_motion(net, dofs, c, q, E);
    const double dfN = -sign * net.normal_stiffness[c] * net.normal[c].dot(mo.dl);
    if (net.normal_force[c] + probe_strain * dfN < 0) ++cc.n_opening;
    if (!candidate[c]) continue;
    const double lambda = sign * plastic_multiplier_rate(net, c, mo.dl, mo.theta_i, mo.theta_j);
    const double scale = net.tangential_stiffness[c] * mo.dl.norm() + 1e-300;
    const bool sliding = states[c] == ContactState::sliding;
    if (sliding) {
      ++cc.n_sliding_assumed;
      if (lambda < -consistency_tie * scale) {
        ++cc.n_stop_sliding;
        if (violators) violators->push_back(c);
      }
    } else if (lambda > consistency_tie * scale) {
      ++cc.n_start_sliding;
      if (violators) violators->push_back(c);
    }
  }
  return cc;
}

// Contacts that may slide: at the cap (the network's sliding flags), with a tangential spring
// and force.
std::vector<std::uint8_t> cap_candidates(const ContactNetwork& net, const RattlerRemoval& rattlers) {
  std::vector<std::uint8_t> candidate(net.n_contacts(), 0);
  for (std::size_t c = 0; c < net.n_contacts(); ++c)
    candidate[c] = rattlers.active_contact[c] && net.sliding[c] && net.tangential_stiffness[c] > 0 &&
                   net.tangential_force[c].squaredNorm() > 0;
  return candidate;
}

}  // namespace

// What a factorisation costs in GMRES iterations on its factors. From work counts, not timings, so
// that a network takes the same path (the same factorisations and iterations) on every run and
// under any load: the factorisation's flops over those of one iteration of one column when the
// columns re-solve in lockstep, i.e. the solve's flops on the factors (2 per entry of L and U; 4
// per entry of a Cholesky factor, used twice) and a fifth more for the product with K and the
// Gram-Schmidt work, weighted by how much slower a block solve runs per flop (it streams the
// factors from memory; the factorisation is dense BLAS-3). That ratio, measured with MUMPS at
// 10,000 spheres (star 3: 3.7e11 flops factorised in 12.9 s; six columns solved on 1.2e8 entries in
// 0.29 s): 2.9e10 / 5.0e9 flop/s = 5.8. The timed estimate it replaces gave the same count there
// (222) and one that varied with the load elsewhere (test LibdemPackings.ContactsAtTheCoulombLimit).
constexpr double block_solve_slowdown = 5.8;

int break_even_iterations(const SolverReport& factorised) {
  const double per_entry = factorised.backend == "cholmod" ? 4.0 : 2.0;
  const double iteration = 1.2 * block_solve_slowdown * per_entry * factorised.factor_nonzeros;
  if (!(factorised.flops > 0) || !(iteration > 0)) return resolve_max_iterations;  // no counts: let GMRES run
  return std::clamp(static_cast<int>(factorised.flops / iteration), resolve_min_iterations, resolve_max_iterations);
}

ContactMode parse_contact_mode(const std::string& s) {
  if (s == "frozen") return ContactMode::frozen;
  if (s == "sliding") return ContactMode::sliding;
  throw std::invalid_argument("--contacts: unknown value '" + s + "' (frozen or sliding)");
}
Direction parse_direction(const std::string& s) {
  if (s == "loading") return Direction::loading;
  if (s == "unloading") return Direction::unloading;
  throw std::invalid_argument("--direction: unknown value '" + s + "' (loading or unloading)");
}
std::string to_string(ContactMode m) { return m == ContactMode::frozen ? "frozen" : "sliding"; }
std::string to_string(Direction d) { return d == Direction::loading ? "loading" : "unloading"; }

StaticSolveResult static_solve(const ContactNetwork& net, const SolveOptions& opt) {
  const auto t_start = Clock::now();
  StaticSolveResult R;
  R.options = opt;
  R.n_particles = net.n_particles();
  R.n_contacts = net.n_contacts();
  R.rotations = net.rotations();

  auto t0 = Clock::now();
  const RattlerRemoval rattlers = remove_rattlers(net);
  R.timings.rattlers = seconds_since(t0);
  R.n_rattlers = rattlers.n_rattlers;
  R.rattler_passes = rattlers.passes;
  for (auto a : rattlers.active_contact) R.n_active_contacts += a;
  // The pinned particle is the best-connected one: pinning a particle held by two contacts would
  // turn its local floppy mode (rotation about the chord, with a translation) into a collective one.
  {
    std::vector<int> degree(net.n_particles(), 0);
    for (std::size_t c = 0; c < net.n_contacts(); ++c)
      if (rattlers.active_contact[c]) ++degree[net.first[c]], ++degree[net.second[c]];
    int best = -1;
    for (std::size_t p = 0; p < net.n_particles(); ++p)
      if (rattlers.active_particle[p] && degree[p] > best) {
        best = degree[p];
        R.pinned_particle = static_cast<std::int32_t>(p);
      }
  }
  if (R.pinned_particle < 0)
    throw std::runtime_error("static solve: no particle is held by the network (all " + std::to_string(R.n_particles) +
                             " are rattlers with fewer than " + std::to_string(rattlers.min_contacts) + " contacts)");
  const DofMap dofs = make_dofs(rattlers.active_particle, R.rotations, R.pinned_particle);
  R.n_unknowns = static_cast<std::size_t>(dofs.size);

  // State of the network: stress, balance, stiffness range.
  {
    const double V = net.volume();
    std::vector<Vec3> net_force(net.n_particles(), Vec3::Zero());
    double sum_contact = 0;
    R.min_normal_stiffness = INFINITY;
    for (std::size_t c = 0; c < net.n_contacts(); ++c) {
      if (!rattlers.active_contact[c]) continue;
      const Vec3 F = net.contact_force(c);
      R.stress -= F * net.branch[c].transpose() / V;
      net_force[net.second[c]] += F;
      net_force[net.first[c]] -= F;
      sum_contact += F.norm();
      R.min_normal_stiffness = std::min(R.min_normal_stiffness, net.normal_stiffness[c]);
      R.max_normal_stiffness = std::max(R.max_normal_stiffness, net.normal_stiffness[c]);
    }
    R.stress = 0.5 * (R.stress + R.stress.transpose());
    R.pressure = -R.stress.trace() / 3.0;
    double sum_net = 0;
    std::size_t n_active = 0;
    for (std::size_t p = 0; p < net.n_particles(); ++p)
      if (rattlers.active_particle[p]) sum_net += net_force[p].norm(), ++n_active;
    if (sum_contact > 0 && n_active > 0)
      R.unbalanced_force_ratio = (sum_net / n_active) / (sum_contact / R.n_active_contacts);
    if (R.unbalanced_force_ratio > 1e-3)
      R.warnings.push_back("the network is not in equilibrium (unbalanced force ratio " + sci(R.unbalanced_force_ratio) +
                           "): the tangent is that of a non-equilibrium state");
    if (R.max_normal_stiffness > 1e5 * R.min_normal_stiffness)
      R.warnings.push_back("normal stiffnesses span " + sci(R.max_normal_stiffness / R.min_normal_stiffness) +
                           " (contacts with vanishing overlap): expect an ill-conditioned K");
  }

  R.bulk_reuss = reuss_bulk_bound(net, rattlers.active_contact);

  // Contacts at the Coulomb cap, and the slip state each is assumed to be in.
  std::vector<std::uint8_t> candidate(net.n_contacts(), 0);
  std::vector<ContactState> states(net.n_contacts(), ContactState::sticking);
  if (opt.contacts == ContactMode::sliding) {
    candidate = cap_candidates(net, rattlers);
    if (opt.direction == Direction::loading)
      for (std::size_t c = 0; c < net.n_contacts(); ++c)
        if (candidate[c]) states[c] = ContactState::sliding;
  }
  for (auto s : states) R.n_sliding += s == ContactState::sliding;

  // The consistent sliding solve re-solves single columns on nearby matrices: the base's LU
  // factors are kept for that (direct backends; an iterative one re-solves from scratch).
  const bool keep_factors = opt.contacts == ContactMode::sliding && opt.consistent && opt.resolve_on_factors;
  std::shared_ptr<const Factor> base;
  System sys = prepare_system(net, dofs, rattlers, states, opt, R.timings);
  ColumnsSolved solved = solve_columns(sys, dofs, opt, R.timings, keep_factors ? &base : nullptr);
  R.A_affine = solved.assembly.stress_strain;
  R.asymmetry = solved.assembly.asymmetry;
  t0 = Clock::now();
  R.A = solved.assembly.stress_strain - solved.assembly.stress_dofs * solved.X;
  R.timings.tensor += seconds_since(t0);
  R.floppy_modes = solved.modes;
  R.singular = solved.singular;
  R.global_tether = solved.tether;
  R.residual = solved.residual;
  double solver_residual = solved.solver_residual;
  bool solves_converged = solved.converged;
  R.solver = solved.report;
  R.dofs = dofs;
  R.fluctuations = -solved.X;
  for (const auto& w : solved.warnings) R.warnings.push_back(w);
  const Eigen::VectorXd D_inverse = sys.D.cwiseInverse();

  if (opt.contacts == ContactMode::sliding) {
    // Active-set iteration, per column: flip every violator, re-solve, until the assumed states
    // agree with the increment they produce. The columns go in rounds, so that the re-solves of
    // all columns on the same factors run as one lockstep GMRES (one block solve per iteration).
    // Each re-solve starts from the column's last answer on its last factors; a new factorisation
    // only when that would not converge within what the factorisation costs.
    struct ColumnRun {
      std::vector<std::size_t> violators;
      std::vector<ContactState> states;
      Eigen::VectorXd guess;
      // Every column starts on the base's factors; a column that needs its own keeps them for its
      // later re-solves, which then change only the few contacts of that iteration.
      std::shared_ptr<const Factor> base;
      std::vector<ContactState> base_states;  // the slip states `base` factorises
      int max_gmres = 0, iterations = 1, gmres_iterations = 0, factorisations = 0;
      bool entered = false, active = false, settled = false;
      std::size_t fewest = SIZE_MAX;  // violators: the fewest seen
      int stalled = 0;                // rounds since they last became fewer
    };
    // A column whose violators have not become fewer for `stall_rounds` rounds has stopped getting
    // anywhere: flipping every violator cycled at sheared 10,000-sphere star points (the same
    // thousands of contacts flipping back and forth, all six columns unsettled after 30 solves, 578 s
    // at gamma/Phi0 = 0.5), and flipping one at a time (Murty's rule, tried) was slower still without
    // settling. Such a column stops there, unsettled: its A is the last solve's, and the report says
    // so (converged false, its violator counts, a warning).
    constexpr int stall_rounds = 3;
    std::array<ColumnRun, 6> runs;
    for (int m = 0; m < 6; ++m) {
      ColumnRun& run = runs[m];
      R.consistency[m] = check_column(net, dofs, rattlers, candidate, states, -solved.X.col(m), m, opt.probe_strain,
                                      opt.column_sign[m], opt.consistent ? &run.violators : nullptr);
      run.entered = run.active = opt.consistent && !run.violators.empty();
      if (!run.active) continue;
      run.states = states;
      run.guess = D_inverse.cwiseProduct(solved.X.col(m));
      run.base = base;
      run.base_states = states;
    }
    while (true) {
      std::vector<int> ms;
      for (int m = 0; m < 6; ++m) {
        ColumnRun& run = runs[m];
        if (!run.active) continue;
        if (run.violators.size() < run.fewest) run.fewest = run.violators.size(), run.stalled = 0;
        else ++run.stalled;
        if (run.iterations >= opt.max_active_set_iterations || run.stalled >= stall_rounds) run.active = false;
        else ms.push_back(m);
      }
      if (ms.empty()) break;
      std::array<System, 6> col_sys;
      std::array<ColumnsSolved, 6> again;
      std::array<bool, 6> resolved{};
      // GMRES converges within rank(K - base) + 1 iterations, and each changed contact adds one to
      // that rank (a rank-one change of its tangent): past twice the break-even count the attempt
      // would most likely be wasted.
      std::vector<std::pair<const Factor*, int>> by_factor;
      for (int m : ms) {
        ColumnRun& run = runs[m];
        for (std::size_t c : run.violators)
          run.states[c] = run.states[c] == ContactState::sliding ? ContactState::sticking : ContactState::sliding;
        col_sys[m] = prepare_system(net, dofs, rattlers, run.states, opt, R.timings);
        std::size_t changed = 0;
        for (std::size_t c = 0; c < run.states.size(); ++c) changed += run.states[c] != run.base_states[c];
        if (run.base && run.max_gmres == 0) run.max_gmres = break_even_iterations(solved.report);
        if (run.base && static_cast<int>(changed) <= 2 * run.max_gmres) by_factor.emplace_back(run.base.get(), m);
      }
      // One lockstep GMRES per shared factor.
      std::stable_sort(by_factor.begin(), by_factor.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      for (std::size_t first = 0, last = 0; first < by_factor.size(); first = last) {
        std::vector<System*> systems;
        std::vector<int> cols, max_its;
        std::vector<Eigen::VectorXd> guesses;
        for (last = first; last < by_factor.size() && by_factor[last].first == by_factor[first].first; ++last) {
          const int m = by_factor[last].second;
          systems.push_back(&col_sys[m]);
          cols.push_back(m);
          guesses.push_back(runs[m].guess);
          max_its.push_back(runs[m].max_gmres);
        }
        std::vector<ColumnsSolved> s = resolve_columns(systems, dofs, cols, guesses, *by_factor[first].first, max_its,
                                                       R.timings);
        for (std::size_t k = 0; k < cols.size(); ++k) {
          runs[cols[k]].gmres_iterations += s[k].report.iterations;
          resolved[cols[k]] = s[k].converged;
          again[cols[k]] = std::move(s[k]);
        }
      }
      for (int m : ms) {
        ColumnRun& run = runs[m];
        if (!resolved[m]) {
          again[m] = solve_columns(col_sys[m], dofs, opt, R.timings, keep_factors ? &run.base : nullptr);
          if (run.base) {
            run.max_gmres = break_even_iterations(again[m].report);
            run.base_states = run.states;
          }
          ++run.factorisations;
        }
        ++run.iterations;
        run.violators.clear();
        const Eigen::VectorXd q = -again[m].X.col(m);
        run.guess = D_inverse.cwiseProduct(again[m].X.col(m));
        ColumnConsistency cc = check_column(net, dofs, rattlers, candidate, run.states, q, m, opt.probe_strain,
                                            opt.column_sign[m], &run.violators);
        t0 = Clock::now();
        R.A.col(m) = again[m].assembly.stress_strain.col(m) - again[m].assembly.stress_dofs * again[m].X.col(m);
        R.A_affine.col(m) = again[m].assembly.stress_strain.col(m);
        R.fluctuations.col(m) = q;
        R.timings.tensor += seconds_since(t0);
        R.residual = std::max(R.residual, again[m].residual);
        solver_residual = std::max(solver_residual, again[m].solver_residual);
        solves_converged = solves_converged && again[m].converged;
        for (const auto& w : again[m].warnings)
          if (std::find(R.warnings.begin(), R.warnings.end(), w) == R.warnings.end()) R.warnings.push_back(w);
        R.consistency[m] = cc;
        if (run.violators.empty()) run.settled = true, run.active = false;
      }
    }
    for (int m = 0; m < 6; ++m) {
      const ColumnRun& run = runs[m];
      if (!run.entered) continue;
      R.consistency[m].iterations = run.iterations;
      R.consistency[m].gmres_iterations = run.gmres_iterations;
      R.consistency[m].factorisations = run.factorisations;
      R.consistency[m].converged = run.settled;
      if (!run.settled)
        R.warnings.push_back("active set of strain column " + std::to_string(m) + " did not settle in " +
                             std::to_string(run.iterations) + " solves" +
                             (run.stalled >= stall_rounds
                                  ? ": its " + std::to_string(run.violators.size()) + " violators were not fewer for " +
                                        std::to_string(stall_rounds) + " rounds (the iteration cycles)"
                                  : std::string()));
    }
  }

  for (const FloppyMode& f : R.floppy_modes)
    if (f.excited) R.defined = false;
  if (!solves_converged) R.defined = false;
  if (R.residual > excitation_residual + 10 * solver_residual) R.defined = false;
  if (!R.defined && solves_converged)
    R.warnings.push_back("the strain load excites floppy modes (relative residual " + sci(R.residual) +
                         "): A is not determined by this network");
  R.timings.total = seconds_since(t_start);
  return R;
}

StaticSolveResult unloading_from_sticking(const StaticSolveResult& sticking, const ContactNetwork& net,
                                          const SolveOptions& opt) {
  const bool all_stick = sticking.options.contacts == ContactMode::frozen ||
                         sticking.options.direction == Direction::unloading;
  if (opt.contacts != ContactMode::sliding || opt.direction != Direction::unloading || opt.consistent || !all_stick ||
      opt.geometric != sticking.options.geometric)
    throw std::invalid_argument("unloading_from_sticking: needs a solve with every contact sticking and the same "
                                "prestress terms, for a non-iterated sliding unloading solve");
  const auto t_start = Clock::now();
  const RattlerRemoval rattlers = remove_rattlers(net);
  if (net.n_contacts() != sticking.n_contacts || rattlers.n_rattlers != sticking.n_rattlers ||
      static_cast<std::size_t>(sticking.fluctuations.rows()) != sticking.n_unknowns)
    throw std::invalid_argument("unloading_from_sticking: the solve given is of another network");
  StaticSolveResult R = sticking;
  R.options = opt;
  R.n_sliding = 0;
  const std::vector<std::uint8_t> candidate = cap_candidates(net, rattlers);
  const std::vector<ContactState> states(net.n_contacts(), ContactState::sticking);
  for (int m = 0; m < 6; ++m)
    R.consistency[m] = check_column(net, R.dofs, rattlers, candidate, states, R.fluctuations.col(m), m,
                                    opt.probe_strain, opt.column_sign[m], nullptr);
  R.timings = Timings{};
  R.timings.rattlers = R.timings.total = seconds_since(t_start);
  return R;
}

}  // namespace stiff
