#include "libdem/parallel/team.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include <pthread.h>

#if defined(__linux__)
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#endif

#include "libdem/parallel/cpu_use.hpp"
#include "libdem/parallel/reduce.hpp"

namespace dem {

namespace {

using Clock = std::chrono::steady_clock;

// How long a waiting thread spins before it sleeps: about twice what waking a sleeping thread
// costs (a futex through a hypervisor), so a wait costs at most about twice the best choice made
// in hindsight (the classic bound for spin-then-block).
constexpr auto spin_limit = std::chrono::microseconds(50);

// When other work wants our cores, spinning costs more than that bound says: Linux lets a thread
// that wakes from sleep preempt a running one at once, but a spinning thread queues for its time
// slice like any other. The team notices it where no other cause is possible: the caller waits
// for the workers' shares, which end within one item of each other (SharedItems), so a wait far
// longer than an item means a worker lost its core. If the process had lately much less CPU
// time than its threads had wall time (another process on our cores), every wait then sleeps at
// once for a while, and spinning is tried again after. A worker also loses its core when the
// hypervisor pauses our virtual CPU for another machine's work (CPU use stays high): sleeping
// gives nothing to anyone then, and costs a wake at every loop for the while, so that case keeps
// spinning.
constexpr auto descheduled_wait = std::chrono::microseconds(300);
constexpr auto sleep_at_once_for = std::chrono::milliseconds(100);
constexpr double busy_cpu_use = 0.8;  // below it, other work shares our cores


inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// A word threads wait on for a change, asleep in the kernel (a futex) once they stop spinning.
// Not std::atomic::wait: GCC 12's yields the core four times before it sleeps (sched_yield),
// which beside a busy process hands that process the core for the rest of its time slice.
struct WaitWord {
  std::atomic<std::uint32_t> value{0};
  std::atomic<int> sleepers{0};

  // Waits until the word no longer holds `old` (spinning up to `spin`, then asleep), and
  // returns what it holds then.
  std::uint32_t wait_change(std::uint32_t old, Clock::duration spin) {
    const auto start = Clock::now();
    for (int i = 1;; ++i) {
      const std::uint32_t now = value.load(std::memory_order_acquire);
      if (now != old) return now;
      relax();
      if (i % 64 == 0 && Clock::now() - start > spin) break;
    }
    // Counted before the value is read again (both seq_cst), so a writer either sees a sleeper
    // and wakes it, or this thread sees the new value and does not sleep.
    sleepers.fetch_add(1);
    std::uint32_t now;
    while ((now = value.load()) == old) sleep_while(old);
    sleepers.fetch_sub(1);
    return now;
  }
  // After a change of value (seq_cst): wakes the threads asleep on it, if any.
  void wake_all() {
    if (sleepers.load() > 0) wake();
  }

 private:
#if defined(__linux__)
  std::uint32_t* address() { return reinterpret_cast<std::uint32_t*>(&value); }
  void sleep_while(std::uint32_t old) {  // returns at once if the value is no longer old
    syscall(SYS_futex, address(), FUTEX_WAIT_PRIVATE, old, nullptr, nullptr, 0);
  }
  void wake() { syscall(SYS_futex, address(), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0); }
#else
  void sleep_while(std::uint32_t old) { value.wait(old); }
  void wake() { value.notify_all(); }
#endif
};

// Set in the child of a fork: the workers are threads of the parent, so the child runs every
// share itself (a caller that forks and then steps an engine without exec would otherwise wait
// forever for workers it does not have).
std::atomic<bool> forked_child{false};
void after_fork_in_child() { forked_child.store(true, std::memory_order_relaxed); }

class Team {
 public:
  ~Team() {
    if (forked_child.load(std::memory_order_relaxed)) {
      // The handles name the parent's threads: never joined here, their memory left as it is.
      new std::vector<std::thread>(std::move(workers_));
      return;
    }
    stop_.store(true, std::memory_order_relaxed);
    post(0);
    for (std::thread& w : workers_) w.join();
  }

  // Caller holds mutex_.
  void run(int threads, void (*body)(void*, int, int), void* context) {
    static const int fork_handler = pthread_atfork(nullptr, nullptr, after_fork_in_child);
    (void)fork_handler;
    while (static_cast<int>(workers_.size()) < threads - 1) {
      const int index = static_cast<int>(workers_.size()) + 1;
      workers_.emplace_back([this, index, seen = job_.value.load(std::memory_order_relaxed)] { work(index, seen); });
    }
    body_ = body;
    context_ = context;
    remaining_.value.store(static_cast<std::uint32_t>(threads - 1), std::memory_order_relaxed);
    post(threads);
    body(context, 0, threads);
    const auto done = Clock::now();
    for (std::uint32_t left; (left = remaining_.value.load(std::memory_order_acquire)) != 0;) remaining_.wait_change(left, spin());
    const auto now = Clock::now();
    if (now - done > descheduled_wait && cpu_use_.share(now, threads) < busy_cpu_use)
      sleep_at_once_until_.store((now + sleep_at_once_for).time_since_epoch().count(), std::memory_order_relaxed);
    cpu_use_.sample(now);
  }

  std::mutex mutex_;

 private:
  Clock::duration spin() const {
    const Clock::rep now = Clock::now().time_since_epoch().count();
    return now < sleep_at_once_until_.load(std::memory_order_relaxed) ? Clock::duration::zero() : Clock::duration(spin_limit);
  }

  // The job word: a counter in the high 24 bits (a new value per job), the job's thread count
  // in the low 8, read together so a worker that does not take part never reads the job's
  // other fields (which the next job may be writing).
  void post(int threads) {
    const std::uint32_t next = ((job_.value.load(std::memory_order_relaxed) >> 8) + 1) << 8 | static_cast<std::uint32_t>(threads);
    job_.value.store(next);
    job_.wake_all();
  }

  // `seen`: the job word when the worker was made (the jobs before it are not its own).
  void work(int index, std::uint32_t seen) {
    for (;;) {
      seen = job_.wait_change(seen, spin());
      if (stop_.load(std::memory_order_relaxed)) return;
      if (index < static_cast<int>(seen & 0xff)) {
        body_(context_, index, static_cast<int>(seen & 0xff));
        if (remaining_.value.fetch_sub(1) == 1) remaining_.wake_all();
      }
    }
  }

  std::vector<std::thread> workers_;
  WaitWord job_, remaining_;
  std::atomic<bool> stop_{false};
  void (*body_)(void*, int, int) = nullptr;
  void* context_ = nullptr;
  std::atomic<Clock::rep> sleep_at_once_until_{0};  // Clock time: before it, no thread spins
  RecentCpuUse cpu_use_;  // the caller's (it holds mutex_)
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
  if (threads <= 1 || forked_child.load(std::memory_order_relaxed) || !lock.owns_lock()) {
    for (int i = 0; i < threads; ++i) body(context, i, threads);
    return;
  }
  t.run(threads, body, context);
}

}  // namespace dem
