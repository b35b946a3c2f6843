#include "libstiff/theory/pair_relaxation.hpp"

#include <algorithm>
#include <cstdint>

#include "libstiff/solve/stopwatch.hpp"

namespace stiff {

TheoryEstimate affine_estimate(const PairSystem& S, const SolveOptions& opt) {
  const auto t0 = Clock::now();
  TheoryEstimate est;
  est.name = "affine";
  est.A = est.A_affine = S.affine;
  std::vector<unsigned> stop(S.state.size(), 0);
  for (std::size_t c = 0; c < S.state.size(); ++c)
    if (S.state[c] == ContactState::sliding) stop[c] = stop_sliding_columns(S, c, Matrix12x6::Zero(), opt.column_sign);
  finish_estimate(est, stop, S.n_sliding, seconds_since(t0));
  return est;
}

TheoryEstimate pair_relaxation(const PairSystem& S, const SolveOptions& opt) {
  const auto t0 = Clock::now();
  const ContactNetwork& net = *S.network;
  const std::size_t nc = net.n_contacts();
  // Corrections summed per fixed block of contacts, then the blocks in order: the same sum for any
  // thread count, without a per-contact array.
  constexpr std::int64_t block = 256;
  const std::int64_t n_blocks = (static_cast<std::int64_t>(nc) + block - 1) / block;
  std::vector<Matrix6> correction(n_blocks, Matrix6::Zero());
  std::vector<unsigned> stop(nc, 0);
  std::vector<std::uint8_t> pseudo(nc, 0);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::int64_t b = 0; b < n_blocks; ++b)
    for (std::int64_t c = b * block; c < std::min<std::int64_t>((b + 1) * block, nc); ++c) {
      if (!S.backbone.active_contact[c]) continue;
      const PairSolution sol = solve_pair(network_pair_problem(S, c), S.rotations, net.first[c] == net.second[c]);
      correction[b] += S.element[c].stress_dofs.lazyProduct(sol.q);  // 6x12 by 12x6: no GEMM
      pseudo[c] = sol.pseudo_inverse;
      if (S.state[c] == ContactState::sliding) stop[c] = stop_sliding_columns(S, c, sol.q, opt.column_sign);
    }
  TheoryEstimate est;
  est.name = "pair";
  est.A_affine = S.affine;
  est.A = S.affine;
  for (const Matrix6& m : correction) est.A += m;
  for (std::size_t c = 0; c < nc; ++c) {
    if (!S.backbone.active_contact[c]) continue;
    ++est.n_pairs;
    est.n_pseudo_inverse += pseudo[c];
  }
  finish_estimate(est, stop, S.n_sliding, seconds_since(t0));
  return est;
}

TheoryEstimate network_pair_relaxation(const ContactNetwork& net, const SolveOptions& opt) {
  const auto t0 = Clock::now();
  const PairSystem S = build_pair_system(net, opt);
  TheoryEstimate est = pair_relaxation(S, opt);
  est.seconds = seconds_since(t0);
  if (S.n_sliding == 0) {
    est.symmetry.floor = est.symmetry.defect;
  } else {
    SolveOptions sticking = opt;
    sticking.contacts = ContactMode::frozen;
    est.symmetry.floor = pair_relaxation(build_pair_system(net, sticking), sticking).symmetry.defect;
  }
  return est;
}

}  // namespace stiff
