#pragma once
// Where `strata run`, `strata check` and `strata sweep` open the device,
// build kernels and run jobs: in this process, or in a worker process under
// this one (supervisor.hpp). The commands decide what to build and run, in
// what order, and what it means; an executor only does it and says what
// happened, so both places behave the same but for what a crash can take.
// What item i of a batch is, how it builds and what running it does (a job
// run into the out dir, or a job's sweep) is the command's Work.
#include <chrono>
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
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

class Device;

// A command's items, one per job, built and run by an executor: in the
// worker process when isolated, so a Work must not touch OpenCL before
// build() or run() is called.
// What a Work's run tells `launched` after each launch: the seconds since
// the one before (or since the clock was made).
class LaunchClock {
 public:
  explicit LaunchClock(const std::function<void(double)>& launched)
      : launched_(launched), last_(std::chrono::steady_clock::now()) {}
  void tick() {
    const auto now = std::chrono::steady_clock::now();
    if (launched_) launched_(std::chrono::duration<double>(now - last_).count());
    last_ = now;
  }

 private:
  const std::function<void(double)>& launched_;
  std::chrono::steady_clock::time_point last_;
};

class Work {
 public:
  virtual ~Work() = default;
  // Builds item i's kernels (printing why not on err).
  virtual BuildOutcome build(std::size_t i, Device& device, ProgramCache& cache,
                             std::ostream& err) = 0;
  // Runs item i (built, or built now), prints its line and says how it went;
  // `stop` is polled after each launch (true: stop there, as a signal or the
  // time limit asks) and `launched` is told the seconds since the launch
  // before. May throw: the item failed, with why.
  virtual JobReport run(std::size_t i, Device& device, ProgramCache& cache,
                        const std::function<bool()>& stop, bool& timed_out,
                        const std::function<void(double)>& launched, std::ostream& out,
                        std::ostream& err) = 0;
  // What of item i is kept when its worker was killed while running it: a
  // clause that starts "; ".
  virtual std::string kept_after_kill(std::size_t i) const = 0;
};

// `strata run`'s and `strata check`'s: each job run into the out dir, from
// its checkpoint if it has one (`warm`: kernels warmed up after building).
std::unique_ptr<Work> job_work(const std::vector<Job>& jobs, const RunRequest& req, bool warm);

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

// In this process. `jobs` (whose names, files and time limits the messages
// use) and `work` outlive the executor. `launched`, when given, is called
// after each launch of a running job with the seconds since the one before
// (a worker's sign of life to its supervisor).
std::unique_ptr<Executor> in_process_executor(const std::vector<Job>& jobs, Work& work,
                                              const RunRequest& req, std::ostream& out,
                                              std::ostream& err,
                                              std::function<void(double)> launched = {});

}  // namespace strata
