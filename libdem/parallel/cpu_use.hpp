#pragma once
// How much of its cores the process got lately: what tells the team (team.cpp) whether a worker
// that lost its core lost it to another process on our cores (sleep, and let that process run)
// or to the hypervisor pausing our virtual CPU (keep spinning: sleeping gives nothing to anyone).
#include <chrono>

namespace dem {

// The process's CPU time, s (all its threads, user and system; bench_dem_throughput's CPU use too).
double process_cpu_seconds();

// The share of `threads` cores the process used lately: its CPU time over the threads' wall time
// since a sample 10-20 ms old (sample() keeps at most one per 10 ms). Before two samples, or
// after a long pause, the window is long and the share low.
class RecentCpuUse {
 public:
  using Clock = std::chrono::steady_clock;
  void sample(Clock::time_point now);
  double share(Clock::time_point now, int threads) const;

 private:
  static constexpr auto window = std::chrono::milliseconds(10);
  struct Sample {
    Clock::time_point wall{};
    double cpu = 0;
  } older_, newer_;
};

}  // namespace dem
