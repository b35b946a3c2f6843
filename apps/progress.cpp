#include "apps/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace granstiff {

ProgressBar::ProgressBar()
    : tty_(isatty(fileno(stderr)) != 0), start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

void ProgressBar::update(double fraction, const std::string& status, bool immediately) {
  if (!tty_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!immediately && drawn_ && now - last_draw_ < std::chrono::milliseconds(200)) return;  // 5 redraws a second
  last_draw_ = now;
  drawn_ = true;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const int width = 30, filled = static_cast<int>(fraction * width);
  std::string bar(filled, '#');
  bar.resize(width, '.');
  char eta[32] = "--";
  if (fraction > 0.01) std::snprintf(eta, sizeof eta, "%.0fs", elapsed * (1.0 - fraction) / fraction);
  std::fprintf(stderr, "\r[%s] %3.0f%% %6.1fs ETA %s  %s\033[K", bar.c_str(), 100 * fraction, elapsed,
               eta, status.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (tty_ && drawn_) std::fprintf(stderr, "\n");
}

}  // namespace granstiff
