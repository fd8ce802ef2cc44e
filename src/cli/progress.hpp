#pragma once
// A one-line progress bar with rate and ETA on stderr, drawn only when stderr
// is a terminal, and redrawn at most a few times a second.
#include <chrono>
#include <cstdint>
#include <string>

namespace strata {

class ProgressBar {
 public:
  // unit: what the work is counted in ("samples"; a render's "paths").
  ProgressBar(std::string label, bool enabled, std::string unit = "samples");
  ~ProgressBar();
  void update(std::uint64_t done, std::uint64_t total);
  void finish();

 private:
  std::string label_, unit_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

// True when stderr is a terminal.
bool stderr_is_tty();

}  // namespace strata
