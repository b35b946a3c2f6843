#pragma once
// A progress bar with ETA on stderr, drawn only when stderr is a terminal.
#include <chrono>
#include <string>

namespace granstiff {

class ProgressBar {
 public:
  ProgressBar();
  void update(double fraction, const std::string& status);
  void finish();

 private:
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool drawn_ = false;
};

}  // namespace granstiff
