#pragma once
// Sums over particles that give bitwise the same result for any thread count: fixed chunks, each
// summed in order, then the chunk sums added in order.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "libdem/parallel/team.hpp"

namespace dem {

// Below this many items a loop runs on one thread: a parallel region costs more than it saves,
// and far more when the machine is oversubscribed (threads wait at the barrier for a time slice).
inline constexpr std::int64_t parallel_threshold = 2048;

template <int K, class Term>
std::array<double, K> fixed_order_sum(std::int64_t n, Term term) {
  constexpr std::int64_t chunk = 2048;
  const std::int64_t n_chunks = (n + chunk - 1) / chunk;
  std::vector<std::array<double, K>> partial(static_cast<std::size_t>(n_chunks));
  // On the engine step's team (team.hpp; `term` must not throw): a step that ends with this sum
  // (FIRE) then wakes no sleeping OpenMP worker.
  const int threads = team_threads(n);
  SharedItems chunks = SharedItems::even(n_chunks, threads);
  for_each_item(threads, chunks, [&](std::int64_t c, int) {
    std::array<double, K> s{};
    const std::int64_t end = std::min(n, (c + 1) * chunk);
    for (std::int64_t a = c * chunk; a < end; ++a) {
      const std::array<double, K> term_a = term(a);
      for (int k = 0; k < K; ++k) s[k] += term_a[k];
    }
    partial[static_cast<std::size_t>(c)] = s;
  });
  std::array<double, K> total{};
  for (const auto& s : partial)
    for (int k = 0; k < K; ++k) total[k] += s[k];
  return total;
}

}  // namespace dem
