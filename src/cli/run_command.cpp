#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli/commands.hpp"
#include "cli/executor.hpp"
#include "cli/preamble.hpp"
#include "cli/summary.hpp"
#include "cli/supervisor.hpp"
#include "cl/device.hpp"
#include "core/interrupt.hpp"
#include "core/job_lock.hpp"
#include "run/run.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

// What run and check share: configs read, device open, kernels built.
struct Prepared {
  LoadedConfigs configs;
  std::unique_ptr<Work> work;
  std::unique_ptr<Executor> exec;  // after work: it goes first
  std::vector<std::size_t> built;        // jobs (indices into configs.jobs) whose kernels built
  std::vector<std::string> refusal;      // per job: why it cannot run as asked, or ""
  std::vector<std::string> describe;     // per job
  std::vector<JobReport> refused;        // jobs that will not run (build errors)
  std::size_t config_errors = 0;
};

// False (with *status set and the reason printed) when nothing may run.
// With keep_going, bad configs and kernels are reported and left out.
bool prepare_all(const RunRequest& req, Prepared& p, std::ostream& out, std::ostream& err,
                 int* status, bool warm) {
  std::optional<LoadedConfigs> lc = read_request_configs(req, req.overrides, "running", warm, err);
  if (!lc) {
    *status = kExitUsage;
    return false;
  }
  p.configs = std::move(*lc);
  p.config_errors = p.configs.issues.size();
  const std::vector<Job>& jobs = p.configs.jobs;
  p.work = job_work(jobs, req, warm);
  p.exec = req.isolate ? isolated_executor(jobs, *p.work, req, out, err)
                       : in_process_executor(jobs, *p.work, req, out, err);
  if (!p.exec->open()) {
    *status = p.exec->aborted() ? interrupt_exit_status() : kExitUsage;
    return false;
  }
  p.refusal.resize(jobs.size());
  p.describe.resize(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const BuildOutcome b = p.exec->build(i);
    if (p.exec->aborted()) {
      *status = interrupt_exit_status();
      return false;
    }
    if (b.status == BuildOutcome::Status::Built) {
      p.built.push_back(i);
      p.refusal[i] = b.refusal;
      p.describe[i] = b.describe;
    } else {
      std::string why = "build error";
      if (b.status == BuildOutcome::Status::Crashed)
        why = b.signal ? "build crashed (" + short_signal_name(b.signal) + ")" : "build crashed";
      else if (b.status == BuildOutcome::Status::TimedOut)
        why = "build timed out";
      p.refused.push_back({jobs[i].name, why, NAN, NAN, jobs[i].samples, 0});
    }
  }
  if (!p.refused.empty() && !req.keep_going) {
    err << p.refused.size() << " job" << (p.refused.size() == 1 ? "" : "s")
        << " could not be built; nothing was run" << (warm ? " (--keep-going runs the others)" : "")
        << "\n";
    *status = kExitUsage;
    return false;
  }
  return true;
}

}  // namespace

int run_command(const RunRequest& req, std::ostream& out, std::ostream& err) {
  // From the start: a signal while the kernels build lets them finish, runs
  // nothing and exits 128 + signal. In-process, a second one ends the
  // process at once; isolated, the supervisor counts them and a second one
  // kills the worker.
  InterruptGuard guard(req.isolate ? InterruptGuard::Mode::Counted
                                   : InterruptGuard::Mode::SecondSignalKills);
  Prepared p;
  int status = kExitOk;
  if (!prepare_all(req, p, out, err, &status, true)) return status;
  const std::vector<Job>& jobs = p.configs.jobs;

  // Everything that may refuse the run is checked before the out dir is
  // made: a refused run leaves no trace. Checkpoints and shard targets first
  // (they only read), then the out dir, then each job's lock.
  std::vector<bool> skip(jobs.size(), false);
  std::size_t refused = 0;
  auto refuse = [&](std::size_t i, const std::string& why) {
    err << "error: job '" << jobs[i].name << "': " << why << "\n";
    skip[i] = true;
    ++refused;
  };
  for (std::size_t i : p.built) {
    const Job& job = jobs[i];
    try {
      if (!p.refusal[i].empty()) throw std::runtime_error(p.refusal[i]);
      check_partial_target(req.out_dir, job, req.shard);
      find_checkpoint(req.out_dir, job, req.shard ? req.shard->str() : "", req.restart);
    } catch (const std::exception& e) {
      refuse(i, e.what());
    }
  }
  auto refused_note = [&] {
    err << refused << " job" << (refused == 1 ? "" : "s")
        << " refused; nothing was run (--keep-going runs the others)\n";
  };
  if (refused && !req.keep_going) {
    refused_note();
    return kExitUsage;
  }
  // With --keep-going every job may be refused: then there is nothing to
  // make an out dir for.
  const bool any_to_run = refused < p.built.size();
  if (any_to_run && !ensure_out_dir(req.out_dir, err)) return kExitUsage;
  std::vector<JobLock> locks;
  for (std::size_t i : p.built) {
    if (skip[i]) continue;
    try {
      std::string why;
      if (auto l = JobLock::take_or_explain(req.out_dir, jobs[i].name, &why))
        locks.push_back(std::move(*l));
      else
        refuse(i, why);
    } catch (const std::exception& e) {
      refuse(i, e.what());
    }
  }
  if (refused && !req.keep_going) {
    refused_note();
    return kExitUsage;
  }

  std::vector<JobReport> reports;
  for (std::size_t i : p.built) {
    const Job& job = jobs[i];
    if (skip[i]) {
      reports.push_back({job.name, "refused", NAN, NAN, job.samples, 0});
      continue;
    }
    if (interrupt_signal() || p.exec->aborted()) {
      reports.push_back({job.name, "not run", NAN, NAN, job.samples, 0});
      continue;
    }
    reports.push_back(p.exec->run(i));
  }
  p.exec.reset();  // the worker's last lines come before the summary
  reports.insert(reports.end(), p.refused.begin(), p.refused.end());

  bool all_ok = p.config_errors == 0;
  for (const auto& r : reports) all_ok = all_ok && r.status == "ok";
  if (!req.quiet && (reports.size() > 1 || !all_ok)) {
    out << "\n";
    print_summary(out, reports);
    if (p.config_errors)
      out << p.config_errors << " config error" << (p.config_errors == 1 ? "" : "s")
          << " (listed above): the jobs they are in did not run\n";
  }
  out.flush();
  return batch_exit_status(reports, all_ok);
}

int check_command(const RunRequest& req, std::ostream& out, std::ostream& err) {
  // Isolated, the supervisor needs the signals (a second one kills the
  // worker); in-process, check keeps their default action.
  std::optional<InterruptGuard> guard;
  if (req.isolate) guard.emplace(InterruptGuard::Mode::Counted);
  Prepared p;
  int status = kExitOk;
  if (!prepare_all(req, p, out, err, &status, false)) return status;
  for (std::size_t i : p.built)
    out << p.configs.jobs[i].name << ": ok (" << p.describe[i] << ")\n";
  return interrupt_signal() ? interrupt_exit_status() : kExitOk;
}

int devices_command(std::ostream& out, std::ostream& err) {
  try {
    auto all = list_devices();
    if (all.empty()) {
      err << "no OpenCL devices found: install an OpenCL driver (on Debian: apt-get install "
             "pocl-opencl-icd)\n";
      return kExitJobFailed;
    }
    for (const auto& d : all)
      out << d.id() << "  " << d.type << "  " << d.name << "  [" << d.platform_name << ", "
          << d.version << ", driver " << d.driver << (d.fp64 ? ", fp64" : "") << ", "
          << d.compute_units << " compute units]\n";
    return kExitOk;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitJobFailed;
  }
}

}  // namespace strata
