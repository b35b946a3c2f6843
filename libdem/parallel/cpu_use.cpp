#include "libdem/parallel/cpu_use.hpp"

#include <ctime>

namespace dem {

double process_cpu_seconds() {
  timespec t{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t) != 0) return 0.0;
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void RecentCpuUse::sample(Clock::time_point now) {
  if (now - newer_.wall < window) return;
  older_ = newer_;
  newer_ = {now, process_cpu_seconds()};
}

double RecentCpuUse::share(Clock::time_point now, int threads) const {
  const double wall = std::chrono::duration<double>(now - older_.wall).count() * threads;
  return wall > 0 ? (process_cpu_seconds() - older_.cpu) / wall : 0.0;
}

}  // namespace dem
