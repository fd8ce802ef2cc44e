#pragma once
// The isolated executor: the device, the kernel builds and the jobs live in
// a worker process that this one (the supervisor) forks before it has made
// any OpenCL call, and talks to over pipes. The worker's stdout and stderr
// come through pipes too and are passed on as they arrive, so every line it
// printed survives it.
//
// When the worker dies (a kernel's wild read, an illegal instruction, a
// compiler crash), the job it was on is reported crashed, with the signal,
// and a fresh worker takes the jobs after it. A job past its time limit, or
// one still running a grace period after a signal was passed on (the grace,
// or twice the job's longest launch so far, from the later of the request
// and its last launch's end: the worker says when each launch ends), has its
// worker killed (SIGKILL): a kernel stuck in a loop never returns to the
// loop that polls for a stop. A kernel build still going the grace after
// the job's time limit (a compiler never polls for a stop) has its worker
// killed too, the job then refused like one whose build crashed. A second signal kills the
// worker at once.
//
// The supervisor must not have used OpenCL before it forks (PoCL runs
// threads that a forked child would not have), so it reads configs and
// files only; the worker does all OpenCL work.
#include <iosfwd>
#include <memory>
#include <vector>

#include "cli/executor.hpp"

namespace strata {

// Seconds a worker has to stop by itself after a signal or its time limit,
// at the least.
constexpr double kStopGraceSeconds = 2.0;

// `jobs` and `work` outlive the executor. Needs a counted InterruptGuard
// alive.
std::unique_ptr<Executor> isolated_executor(const std::vector<Job>& jobs, Work& work,
                                            const RunRequest& req, std::ostream& out,
                                            std::ostream& err);

// "SIGSEGV (segmentation fault)" and the like.
std::string signal_name(int sig);
// "SIGSEGV" and the like.
std::string short_signal_name(int sig);

}  // namespace strata
