#include "libstiff/solve/static_solve.hpp"

#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "libstiff/network/rattlers.hpp"
#include "libstiff/solve/prepared_system.hpp"
#include "libstiff/solve/steps.hpp"
#include "libstiff/solve/stopwatch.hpp"

namespace stiff {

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

namespace {

double mean_diagonal(const SparseMatrix& K) {
  double sum = 0;
  for (Eigen::Index k = 0; k < K.rows(); ++k) sum += std::abs(K.coeff(k, k));
  return K.rows() ? sum / static_cast<double>(K.rows()) : 0.0;
}

}  // namespace

StaticSolveResult static_solve(const ContactNetwork& net, const SolveOptions& opt) {
  const auto t_start = Clock::now();
  StaticSolveResult R;
  R.options = opt;
  R.n_particles = net.n_particles();
  R.n_contacts = net.n_contacts();
  R.rotations = net.rotations();
  const bool sliding = opt.contacts == ContactMode::sliding;
  const auto say = [&opt](double fraction, const std::string& phase) {
    if (opt.progress) opt.progress(fraction, phase);
  };
  say(0, "removing rattlers, numbering the unknowns");

  // Prepare: rattlers out, the unknowns numbered with one particle pinned, the slip states
  // assumed, K and L assembled, floppy spins tethered, rotations scaled.
  const NetworkSetup setup = set_up_network(net, opt, R.timings);
  R.n_rattlers = setup.rattlers.n_rattlers;
  R.rattler_passes = setup.rattlers.passes;
  for (auto a : setup.rattlers.active_contact) R.n_active_contacts += a;
  R.pinned_particle = setup.dofs.pinned;
  R.n_unknowns = static_cast<std::size_t>(setup.dofs.size);
  for (auto s : setup.states) R.n_sliding += s == ContactState::sliding;
  say(0.05, "assembling K (" + std::to_string(R.n_unknowns) + " unknowns)");
  PreparedSystem system = prepare_system(net, setup, setup.states, opt, R.timings);
  say(0.15, "solving the six strain columns");
  const double stiffness = mean_diagonal(system.K_solve);

  // Factor or iterate, all six strain columns at once. The consistent sliding solve re-solves
  // columns on nearby matrices: the factors are kept for that.
  std::shared_ptr<const Factor> factors;
  const bool keep_factors = sliding && opt.consistent && opt.resolve_on_factors;
  const ColumnsSolved solved = solve_columns(system, setup.dofs, opt, R.timings, keep_factors ? &factors : nullptr);
  report_solve(solved, R);
  SolveQuality quality{solved.solver_residual, solved.converged};

  // Tensor: A from the solution.
  take_tangent(solved, setup.dofs, R);

  // Active set: whether the assumed slip states agree with each column's increment, and with
  // --consistent the columns re-solved (and their tangent re-taken) until they do.
  if (sliding) say(0.6, "checking the slip states"), settle_active_set(net, setup, opt, solved, factors, system.D, R, quality);

  // The state the tangent is taken at, and the verdict.
  network_stress(net, setup.rattlers, R);
  measure_soft_shares(system.D, stiffness, net.volume(), R);
  give_verdict(quality, R);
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
