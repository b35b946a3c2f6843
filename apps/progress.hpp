#pragma once
// A progress bar with ETA on stderr, drawn only when stderr is a terminal.
#include <chrono>
#include <string>

namespace granstiff {

class ProgressBar {
 public:
  ProgressBar();
  // `immediately`: draw even within 200 ms of the last line (a new phase of a long solve).
  void update(double fraction, const std::string& status, bool immediately = false);
  void finish();

 private:
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool drawn_ = false;
};

}  // namespace granstiff
