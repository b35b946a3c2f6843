#pragma once
// Wall-clock seconds for the timings every solve reports (Timings, SolverReport).
#include <chrono>

namespace stiff {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace stiff
