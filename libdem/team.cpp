#include "libdem/team.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "libdem/reduce.hpp"

namespace dem {

namespace {

using Clock = std::chrono::steady_clock;

// How long a waiting thread spins before it sleeps, at most: about twice what waking a sleeping
// thread costs on these machines (~25 us, futex through a hypervisor), so a wait costs at most
// about twice the best choice made in hindsight (the classic bound for spin-then-block).
constexpr double max_spin_us = 50.0;

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// A waiter's spin budget, adapted to how its waits end. On a quiet machine the other thread is
// running and the wait ends within a few microseconds: the budget stays at its maximum. When
// other work wants the cores (more runnable threads than cores), the thread waited for is often
// descheduled for a time slice, the spin cannot end the wait, and the spinning thread only holds
// a core the other one needs (measured: 1.8x slower than sleeping at once beside one busy
// process). So: each wait that had to sleep halves the budget, each wait that spinning ended
// adds 5 us back.
struct SpinBudget {
  double us = max_spin_us;
  void ended_spinning() { us = std::min(max_spin_us, us + 5.0); }
  void had_to_sleep() { us *= 0.5; }
};

// Waits until `word` no longer holds `old` (spinning up to the budget, then asleep in
// std::atomic::wait, a futex on Linux), and returns what it holds then. The writer notifies.
std::uint32_t wait_change(const std::atomic<std::uint32_t>& word, std::uint32_t old, SpinBudget& budget) {
  const auto start = Clock::now();
  const auto limit = std::chrono::duration<double, std::micro>(budget.us);
  for (int i = 1;; ++i) {
    const std::uint32_t now = word.load(std::memory_order_acquire);
    if (now != old) {
      budget.ended_spinning();
      return now;
    }
    relax();
    if (i % 64 == 0 && Clock::now() - start > limit) break;
  }
  budget.had_to_sleep();
  for (;;) {
    word.wait(old, std::memory_order_acquire);
    const std::uint32_t now = word.load(std::memory_order_acquire);
    if (now != old) return now;
  }
}

class Team {
 public:
  ~Team() {
    stop_.store(true, std::memory_order_relaxed);
    post(0);
    for (std::thread& w : workers_) w.join();
  }

  // Caller holds mutex_.
  void run(int threads, void (*body)(void*, int, int), void* context) {
    while (static_cast<int>(workers_.size()) < threads - 1) {
      const int index = static_cast<int>(workers_.size()) + 1;
      workers_.emplace_back([this, index, seen = job_.load(std::memory_order_relaxed)] { work(index, seen); });
    }
    body_ = body;
    context_ = context;
    remaining_.store(static_cast<std::uint32_t>(threads - 1), std::memory_order_relaxed);
    post(threads);
    body(context, 0, threads);
    for (std::uint32_t left; (left = remaining_.load(std::memory_order_acquire)) != 0;) wait_change(remaining_, left, budget_);
  }

  std::mutex mutex_;

 private:
  // The job word: a counter in the high 24 bits (a new value per job), the job's thread count
  // in the low 8, read together so a worker that does not take part never reads the job's
  // other fields (which the next job may be writing).
  void post(int threads) {
    const std::uint32_t next = ((job_.load(std::memory_order_relaxed) >> 8) + 1) << 8 | static_cast<std::uint32_t>(threads);
    job_.store(next, std::memory_order_release);
    job_.notify_all();
  }

  // `seen`: the job word when the worker was made (the jobs before it are not its own).
  void work(int index, std::uint32_t seen) {
    SpinBudget budget;
    for (;;) {
      seen = wait_change(job_, seen, budget);
      if (stop_.load(std::memory_order_relaxed)) return;
      if (index < static_cast<int>(seen & 0xff)) {
        body_(context_, index, static_cast<int>(seen & 0xff));
        if (remaining_.fetch_sub(1, std::memory_order_acq_rel) == 1) remaining_.notify_one();
      }
    }
  }

  std::vector<std::thread> workers_;
  std::atomic<std::uint32_t> job_{0}, remaining_{0};
  std::atomic<bool> stop_{false};
  void (*body_)(void*, int, int) = nullptr;
  void* context_ = nullptr;
  SpinBudget budget_;  // the caller's, waiting for the workers
};

Team& team() {
  static Team t;
  return t;
}

}  // namespace

int team_threads(std::int64_t items) {
  if (items <= parallel_threshold || omp_in_parallel()) return 1;
  return std::clamp(omp_get_max_threads(), 1, 255);
}

void run_on_team(int threads, void (*body)(void*, int, int), void* context) {
  Team& t = team();
  std::unique_lock lock(t.mutex_, std::try_to_lock);
  if (threads <= 1 || !lock.owns_lock()) {
    for (int i = 0; i < threads; ++i) body(context, i, threads);
    return;
  }
  t.run(threads, body, context);
}

}  // namespace dem
