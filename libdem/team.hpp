#pragma once
// The threads the engine step's three parallel loops run on (the drift, the pair sweep, the
// gather): one team kept for the process, whose idle workers spin for a short while before they
// sleep.
//
// Why not OpenMP's team: a 10,000-sphere step at 2 threads lasts ~300 us and has three parallel
// loops. With OMP_WAIT_POLICY=passive (what a machine shared with other work needs, README
// "Speed") every loop wakes a sleeping worker through the kernel, ~25 us here, and the worker
// starts its share that much late: about a fifth of the step. With OpenMP's default wait policy
// a worker spins ~ms: when another process wants the core, our waiting thread holds it and the
// thread we wait for loses its time slice (2 threads several times slower than 1,
// bench/README.md). Spinning for a bounded time (team.cpp: about twice the cost of a wake) then
// sleeping gets both: no wake inside a step on a quiet machine, and at most that bound wasted
// per loop on a busy one.
#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <utility>

namespace dem {

// How many threads a loop over `items` uses: OpenMP's count (OMP_NUM_THREADS,
// omp_set_num_threads), one below parallel_threshold (reduce.hpp) or inside a parallel region.
int team_threads(std::int64_t items);

// Runs body(context, t, threads) for t = 0 .. threads - 1, each on its own thread (the caller is
// t = 0), and returns when all have returned. The body must not throw. When the team is already
// running a job (another thread's engine), runs every t in turn on the caller instead: the
// results are the same, as every caller's work is split by t alone.
void run_on_team(int threads, void (*body)(void*, int, int), void* context);

template <class Body>
void on_team(int threads, Body&& body) {
  if (threads <= 1) {
    body(0, 1);
    return;
  }
  using B = std::remove_reference_t<Body>;
  run_on_team(threads, [](void* c, int t, int n) { (*static_cast<B*>(c))(t, n); }, &body);
}

// Thread t's share [first, second) of `count` items in one contiguous run, as OpenMP's
// schedule(static) shares a loop: the first count % threads threads take one item more.
inline std::pair<std::int64_t, std::int64_t> static_share(std::int64_t count, int t, int threads) {
  const std::int64_t q = count / threads, r = count % threads;
  const std::int64_t begin = t * q + std::min<std::int64_t>(t, r);
  return {begin, begin + q + (t < r ? 1 : 0)};
}

}  // namespace dem
