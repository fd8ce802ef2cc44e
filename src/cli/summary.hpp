#pragma once
// The table `strata run` prints after a batch of jobs: one row per job with
// its status, estimate ± stderr, samples and time.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace strata {

struct JobReport {
  std::string name;
  // "ok", "failed", "interrupted", "timed out", "crashed (SIGSEGV)" (the
  // signal that ended its worker), "not run", "refused", "build error",
  // "build crashed (SIGSEGV)" or "build timed out"
  std::string status;
  double estimate = 0, standard_error = 0;  // NaN when there is none
  std::uint64_t samples = 0;
  double seconds = 0;
};

void print_summary(std::ostream& out, const std::vector<JobReport>& reports);

}  // namespace strata
