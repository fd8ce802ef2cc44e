#pragma once
// What became of one job (or of one item of a command: a sweep, a
// sampler of `strata compare`), as an executor reports it and the isolated
// worker sends it to its supervisor; and the table `strata run` and
// `strata sweep` print after a batch of jobs: one row per job with its
// status, estimate ± stderr, samples and time.
#include <cstdint>
#include <iosfwd>
#include <optional>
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
  // "failed": what went wrong, as the error printed said it; else "".
  std::string why;
  // A finished vegas job's chi^2/dof over its iterations and whether its
  // result is reliable; none for the other samplers.
  std::optional<double> chi2_dof;
  std::optional<bool> reliable;
  // A finished vector-valued job's estimates and errors, per component
  // (estimate and standard_error are then NaN); empty for one integral.
  std::vector<double> estimates, errors;
};

void print_summary(std::ostream& out, const std::vector<JobReport>& reports);

// The exit status of a batch: 0 when every job finished (all_ok), whatever
// signal came meanwhile; 128 + the signal when one left something to resume
// or redo (a job it stopped, jobs it kept from running); else 1.
int batch_exit_status(const std::vector<JobReport>& reports, bool all_ok);

}  // namespace strata
