#include "libdem/cpu_use.hpp"

#include <sys/resource.h>

namespace dem {

double process_cpu_seconds() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0.0;
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(u.ru_utime) + seconds(u.ru_stime);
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
