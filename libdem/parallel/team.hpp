#pragma once
// The threads the engine step's three parallel loops run on (the drift, the pair sweep, the
// gather): one team kept for the process, whose idle workers spin for a short while before they
// sleep.
//
// Why not OpenMP's team: a step has three short parallel loops. With OMP_WAIT_POLICY=passive
// (what a machine shared with other work needs) every loop wakes a sleeping worker through the
// kernel, and the worker starts its share that much late; with OpenMP's spinning policy a
// waiting thread holds a core another process wants, and the thread we wait for loses its time
// slice. This team spins for a bounded time then sleeps, stops spinning for a while when it sees
// a worker lose its core, and lets a thread that is done take the items left of a slower one
// (SharedItems). bench/README.md has the measurements.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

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

// The items of a parallel loop, each thread taking its own contiguous run in order from the
// front and, when that is done, what is left of the others' runs from their backs. On equal
// cores each thread keeps its own items (the particles it drifted are the ones whose pairs it
// sweeps and gathers, so their data stays in its core's cache); when one core is slower
// (another virtual machine's work on the same physical core) its thread takes fewer, instead of the step waiting for it, and the items that change hands are
// the last of its run, the same ones from step to step. Which thread takes an item changes no
// result: every caller keeps each item's result apart, or takes maxima.
class SharedItems {
 public:
  // Thread t's run: items [run_start[t], run_start[t + 1]), fewer than 2^31 in all.
  explicit SharedItems(const std::vector<std::int64_t>& run_start)
      : threads_(static_cast<int>(run_start.size()) - 1), runs_(new Run[run_start.size() - 1]) {
    for (int t = 0; t < threads_; ++t)
      runs_[t].range.store(pack(run_start[t], run_start[t + 1]), std::memory_order_relaxed);
  }
  // Runs shared out as static_share does.
  static SharedItems even(std::int64_t count, int threads) {
    std::vector<std::int64_t> start(static_cast<std::size_t>(threads) + 1);
    for (int t = 0; t < threads; ++t) start[static_cast<std::size_t>(t)] = static_share(count, t, threads).first;
    start.back() = count;
    return SharedItems(start);
  }
  // The next item for thread t (its own from the front, then the next threads' from the back),
  // or -1 when none is left.
  std::int64_t next(int t) {
    for (int k = 0; k < threads_; ++k) {
      std::atomic<std::uint64_t>& range = runs_[(t + k) % threads_].range;
      std::uint64_t now = range.load(std::memory_order_relaxed);
      for (;;) {
        const std::uint64_t front = now & 0xffffffffu, back = now >> 32;
        if (front >= back) break;
        const std::uint64_t claimed = k == 0 ? now + 1 : now - (std::uint64_t{1} << 32);
        if (range.compare_exchange_weak(now, claimed, std::memory_order_relaxed))
          return static_cast<std::int64_t>(k == 0 ? front : back - 1);
      }
    }
    return -1;
  }

 private:
  static std::uint64_t pack(std::int64_t front, std::int64_t back) {
    return static_cast<std::uint64_t>(front) | static_cast<std::uint64_t>(back) << 32;
  }
  struct alignas(64) Run {  // a cache line each: the owner's claims do not disturb the others'
    std::atomic<std::uint64_t> range{0};  // front in the low 32 bits, back in the high 32
  };
  int threads_;
  std::unique_ptr<Run[]> runs_;
};

// The shared-out loop every caller writes: body(item, t) for each item of `items`, on the
// `threads` threads of the team (t the thread that took the item). The body must not throw.
template <class Body>
void for_each_item(int threads, SharedItems& items, Body&& body) {
  on_team(threads, [&](int t, int) {
    for (std::int64_t item; (item = items.next(t)) >= 0;) body(item, t);
  });
}

}  // namespace dem
