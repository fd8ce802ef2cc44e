#pragma once
// Where `strata run` and `strata check` open the device, build kernels and
// run jobs: in this process, or in a worker process under this one
// (supervisor.hpp). The commands decide what to build and run, in what
// order, and what it means; an executor only does it and says what
// happened, so both places behave the same but for what a crash can take.
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "cli/request.hpp"
#include "cli/summary.hpp"
#include "strata/job.hpp"

namespace strata {

struct BuildOutcome {
  // TimedOut: the build ran past the job's time limit and its worker was
  // killed (isolated only, as is Crashed).
  enum class Status { Built, Failed, Crashed, TimedOut };
  Status status = Status::Failed;  // Failed, Crashed, TimedOut: why is printed
  std::string refusal;             // Built: why it cannot run as asked, or ""
  std::string describe;            // Built: for `strata check`
  int signal = 0;                  // Crashed: what ended the worker
};

class Executor {
 public:
  virtual ~Executor() = default;
  // Opens the device and names it on out (unless quiet or not `announce`);
  // false, with why on err, when there is none that fits.
  virtual bool open(bool announce = true) = 0;
  // Builds job i's kernels (and warms them up when the executor warms).
  // Isolated, a build is bounded by the job's time limit too.
  virtual BuildOutcome build(std::size_t i) = 0;
  // Runs job i into the out dir, from its checkpoint if it has one, stopping
  // at a signal or at its time limit, and prints its line.
  virtual JobReport run(std::size_t i) = 0;
  // True once a second signal has ended everything: nothing more may run.
  virtual bool aborted() const { return false; }
};

// The job's time limit under the request: --time-limit, else its own.
std::optional<double> time_limit_of(const Job& job, const RunRequest& req);

// In this process. `jobs` outlive the executor. `launched`, when given, is
// called after each launch of a running job with the seconds since the one
// before (a worker's sign of life to its supervisor).
std::unique_ptr<Executor> in_process_executor(const std::vector<Job>& jobs, const RunRequest& req,
                                              bool warm, std::ostream& out, std::ostream& err,
                                              std::function<void(double)> launched = {});

}  // namespace strata
