// The consistent sliding solve: each strain column's assumed slip states against the increment they
// produce, and the active-set iteration that flips the violators and re-solves until they agree,
// on the previous factors by GMRES where that is cheaper than a new factorisation.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "libstiff/solve/steps.hpp"
#include "libstiff/solve/stopwatch.hpp"
#include "libstiff/tensor/voigt.hpp"

namespace stiff {

namespace {

// A plastic multiplier rate within this fraction of K_T |dl| of zero is a tie: either slip state
// agrees with the increment. It must exceed the solve's forward error (about 1e-16 / rcond, and
// rcond falls to ~1e-7 at a near-floppy particle with the prestress terms), or a contact whose
// sticking increment lies on the cone flips between its two states for ever.
constexpr double consistency_tie = 1e-6;

// Re-solves of columns on nearby factors: to this relative residual (scaled system). GMRES
// stops when its iterations have cost what a new factorisation would (then one is made: a
// re-solve costs at most twice the factorisation it may save), within these bounds.
constexpr double resolve_tolerance = 1e-12;
constexpr int resolve_min_iterations = 20, resolve_max_iterations = 1000;
constexpr int resolve_restart = 100;

// Column ms[k] of *systems[k] by GMRES on the factors of a nearby system, from guesses[k] (scaled
// units), all in lockstep. A column that does not converge is returned unconverged with its system
// left as it was, for a direct solve.
std::vector<ColumnsSolved> resolve_columns(const std::vector<PreparedSystem*>& systems, const DofMap& dofs,
                                           const std::vector<int>& ms, const std::vector<Eigen::VectorXd>& guesses,
                                           const Factor& base, const std::vector<int>& max_iterations, Timings& t) {
  std::vector<NearbySystem> near(systems.size());
  for (std::size_t k = 0; k < systems.size(); ++k)
    near[k] = {&systems[k]->K_solve, systems[k]->L_scaled.col(ms[k]), guesses[k], max_iterations[k]};
  const std::vector<Solution> s = solve_near(near, base, resolve_tolerance, resolve_restart);
  std::vector<ColumnsSolved> out(systems.size());
  for (std::size_t k = 0; k < systems.size(); ++k) {
    PreparedSystem& sys = *systems[k];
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

}  // namespace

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

// What a factorisation costs in GMRES iterations on its factors. From work counts, not timings, so
// that a network takes the same path (the same factorisations and iterations) on every run and
// under any load: the factorisation's flops over those of one iteration of one column when the
// columns re-solve in lockstep, i.e. the solve's flops on the factors (2 per entry of L and U; 4
// per entry of a Cholesky factor, used twice) and a fifth more for the product with K and the
// Gram-Schmidt work, weighted by how much slower a block solve runs per flop (it streams the
// factors from memory; the factorisation is dense BLAS-3): that ratio is MUMPS's flop rate
// factorising a 10,000-sphere network over its rate solving six columns on the factors.
constexpr double block_solve_slowdown = 5.8;

int break_even_iterations(const SolverReport& factorised) {
  const double per_entry = factorised.backend == "cholmod" ? 4.0 : 2.0;
  const double iteration = 1.2 * block_solve_slowdown * per_entry * factorised.factor_nonzeros;
  if (!(factorised.flops > 0) || !(iteration > 0)) return resolve_max_iterations;  // no counts: let GMRES run
  return std::clamp(static_cast<int>(factorised.flops / iteration), resolve_min_iterations, resolve_max_iterations);
}

void settle_active_set(const ContactNetwork& net, const NetworkSetup& setup, const SolveOptions& opt,
                       const ColumnsSolved& solved, const std::shared_ptr<const Factor>& base,
                       const Eigen::VectorXd& D, StaticSolveResult& R, SolveQuality& quality) {
  const DofMap& dofs = setup.dofs;
  const RattlerRemoval& rattlers = setup.rattlers;
  const std::vector<std::uint8_t>& candidate = setup.candidate;
  const std::vector<ContactState>& states = setup.states;
  const bool keep_factors = opt.consistent && opt.resolve_on_factors;
  const Eigen::VectorXd D_inverse = D.cwiseInverse();
  Clock::time_point t0;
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
  // anywhere: flipping every violator can cycle on sheared packings (the same thousands of
  // contacts flipping back and forth), and flipping one at a time (Murty's rule) is slower still
  // without settling. Such a column stops there, unsettled: its A is the last solve's, and the
  // report says so (converged false, its violator counts, a warning).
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
    if (opt.progress) {
      std::size_t flips = 0;
      for (int m : ms) flips += runs[m].violators.size();
      opt.progress(0.6 + 0.4 * (6.0 - static_cast<double>(ms.size())) / 6.0,
                   "active set: " + std::to_string(ms.size()) + " columns unsettled, " + std::to_string(flips) +
                       " slip states to flip");
    }
    std::array<PreparedSystem, 6> col_sys;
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
      col_sys[m] = prepare_system(net, setup, run.states, opt, R.timings);
      std::size_t changed = 0;
      for (std::size_t c = 0; c < run.states.size(); ++c) changed += run.states[c] != run.base_states[c];
      if (run.base && run.max_gmres == 0) run.max_gmres = break_even_iterations(solved.report);
      if (run.base && static_cast<int>(changed) <= 2 * run.max_gmres) by_factor.emplace_back(run.base.get(), m);
    }
    // One lockstep GMRES per shared factor.
    std::stable_sort(by_factor.begin(), by_factor.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t first = 0, last = 0; first < by_factor.size(); first = last) {
      std::vector<PreparedSystem*> systems;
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
      R.A.col(m) = tangent_column(again[m].assembly, again[m].X, m);
      R.A_affine.col(m) = again[m].assembly.stress_strain.col(m);
      R.fluctuations.col(m) = q;
      R.timings.tensor += seconds_since(t0);
      R.residual = std::max(R.residual, again[m].residual);
      quality.solver_residual = std::max(quality.solver_residual, again[m].solver_residual);
      quality.converged = quality.converged && again[m].converged;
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

}  // namespace stiff
