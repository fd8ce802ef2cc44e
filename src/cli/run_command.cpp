#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cl/device.hpp"
#include "cli/commands.hpp"
#include "cli/preamble.hpp"
#include "cli/progress.hpp"
#include "cli/summary.hpp"
#include "core/interrupt.hpp"
#include "run/kinds.hpp"
#include "run/run.hpp"
#include "strata/error.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// What run and check share: configs read, device open, kernels built.
struct Prepared {
  std::optional<Device> device;
  std::vector<std::unique_ptr<PreparedJob>> jobs;
  std::vector<JobReport> refused;  // jobs that will not run (build errors)
  std::size_t config_errors = 0;
};

// False (with *status set and the reason printed) when nothing may run.
// With keep_going, bad configs and kernels are reported and left out.
bool prepare_all(const RunRequest& req, ProgramCache& cache, Prepared& p, std::ostream& out,
                 std::ostream& err, int* status, bool warm) {
  std::optional<LoadedConfigs> lc = read_request_configs(req, req.overrides, "running", warm, err);
  if (!lc) {
    *status = kExitUsage;
    return false;
  }
  p.config_errors = lc->issues.size();
  p.device = open_request_device(req, out, err);
  if (!p.device) {
    *status = kExitUsage;
    return false;
  }
  for (const auto& j : lc->jobs) {
    if (auto pj = build_job(*p.device, cache, j, req, warm, err))
      p.jobs.push_back(std::move(pj));
    else
      p.refused.push_back({j.name, "build error", NAN, NAN, j.samples, 0});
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

// The line a finished job prints.
void print_outcome(std::ostream& out, const RunRequest& req, const Result& r,
                   std::uint64_t samples) {
  const Job& job = r.job;
  const Estimate& e = r.estimate;
  if (r.image) {
    const Image& img = *r.image;
    out << job.name << ": " << img.width << "x" << img.height << ", mean radiance "
        << fmt("%.6g", e.estimate) << " ± " << fmt("%.3g", e.standard_error) << "  " << img.paths
        << " paths in " << fmt("%.3f", r.seconds) << " s (" << fmt("%.3g", img.paths / r.seconds)
        << " paths/s)";
    if (job.target_rel)
      out << ", " << img.converged << " of " << img.spp.size() << " pixels met the target";
    if (img.nonfinite) out << ", " << img.nonfinite << " NaN/Inf paths left out";
    return;
  }
  out << job.name << ": " << fmt("%.10g", e.estimate) << " ± " << fmt("%.3g", e.standard_error);
  if (!job.is_render() && job.integral().exact) {
    out << " (error " << fmt("%.3g", e.estimate - *job.integral().exact);
    if (e.standard_error > 0)
      out << ", " << fmt("%.2f", std::abs(e.estimate - *job.integral().exact) / e.standard_error)
          << " σ";
    out << ")";
  }
  out << "  " << samples << " samples in " << fmt("%.3f", r.seconds) << " s ("
      << fmt("%.3g", samples / r.seconds) << "/s)";
  if (req.shard) out << ", shard " << req.shard->str() << " (partial)";
  if (e.nonfinite) out << ", " << e.nonfinite << " NaN/Inf samples left out";
  if (r.vegas)
    out << ", χ²/dof " << fmt("%.2f", r.vegas->chi2_dof)
        << (r.vegas->reliable ? "" : " (NOT RELIABLE: see warnings)");
}

JobReport run_one(PreparedJob& pj, const RunRequest& req, const std::optional<Checkpoint>& from,
                  std::ostream& out, std::ostream& err) {
  const Job& job = pj.job();
  if (from && !req.quiet)
    out << job.name << ": resuming from its checkpoint at batch " << from->next_batch << " of "
        << (req.shard ? req.shard->end_batch(pj.batches()) : pj.batches()) << "\n";
  ProgressBar bar(job.name, req.progress && !req.quiet, job.is_render() ? "paths" : "samples");
  RunSettings s;
  s.out_dir = req.out_dir;
  s.shard = req.shard;
  s.checkpoint_interval = req.checkpoint_interval;
  s.stop = [] { return interrupt_signal() != 0; };
  s.progress = [&](std::uint64_t d, std::uint64_t t) { bar.update(d, t); };
  const JobRun run = run_job(pj, s, from);
  bar.finish();
  const Result& r = run.result;
  // A vegas job's samples are all its iterations'; an integral's, those drawn.
  const std::uint64_t samples = r.vegas ? job.samples : r.estimate.used + r.estimate.nonfinite;
  JobReport rep{job.name, "ok", r.estimate.estimate, r.estimate.standard_error, samples, r.seconds};
  if (!r.complete) {
    rep.status = "interrupted";
    if (!run.checkpoint.empty())
      err << job.name << ": interrupted at batch " << r.next_batch << " of " << run.end
          << "; checkpoint saved to " << run.checkpoint.string()
          << " (run the same command again to resume)\n";
    else
      err << job.name << ": interrupted after " << r.next_batch << " of " << pj.batches()
          << " vegas iterations; nothing was saved (a vegas job runs whole: run it again to "
             "start afresh)\n";
    return rep;
  }
  if (!req.quiet) {
    print_outcome(out, req, r, samples);
    out << " -> " << run.written.string() << "\n";
  }
  return rep;
}

}  // namespace

int run_command(const RunRequest& req, std::ostream& out, std::ostream& err) {
  // From the start: a signal while the kernels build lets them finish, runs
  // nothing and exits 128 + signal (a second one ends the process at once).
  InterruptGuard guard;
  ProgramCache cache = program_cache_for(req);
  Prepared p;
  int status = kExitOk;
  if (!prepare_all(req, cache, p, out, err, &status, true)) return status;
  if (!ensure_out_dir(req.out_dir, err)) return kExitUsage;

  // Checkpoints and shard targets are checked before anything runs too.
  std::vector<std::optional<Checkpoint>> resume(p.jobs.size());
  std::vector<bool> skip(p.jobs.size(), false);
  std::vector<JobReport> reports;
  std::size_t refused = 0;
  for (std::size_t i = 0; i < p.jobs.size(); ++i) {
    const Job& job = p.jobs[i]->job();
    try {
      const std::string why = refusal(*p.jobs[i], req.shard);
      if (!why.empty()) throw std::runtime_error(why);
      check_partial_target(req.out_dir, job, req.shard);
      resume[i] = find_checkpoint(req.out_dir, job, req.shard ? req.shard->str() : "", req.restart);
    } catch (const std::exception& e) {
      err << "error: job '" << job.name << "': " << e.what() << "\n";
      skip[i] = true;
      ++refused;
    }
  }
  if (refused && !req.keep_going) {
    err << refused << " job" << (refused == 1 ? "" : "s")
        << " refused; nothing was run (--keep-going runs the others)\n";
    return kExitUsage;
  }

  for (std::size_t i = 0; i < p.jobs.size(); ++i) {
    const Job& job = p.jobs[i]->job();
    if (skip[i]) {
      reports.push_back({job.name, "refused", NAN, NAN, job.samples, 0});
      continue;
    }
    if (interrupt_signal()) {
      reports.push_back({job.name, "not run", NAN, NAN, job.samples, 0});
      continue;
    }
    try {
      reports.push_back(run_one(*p.jobs[i], req, resume[i], out, err));
    } catch (const std::exception& e) {
      err << "error: job '" << job.name << "' failed: " << e.what() << "\n";
      reports.push_back({job.name, "failed", NAN, NAN, job.samples, 0});
    }
  }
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
  if (interrupt_signal()) return interrupt_exit_status();
  return all_ok ? kExitOk : kExitJobFailed;
}

int check_command(const RunRequest& req, std::ostream& out, std::ostream& err) {
  ProgramCache cache = program_cache_for(req);
  Prepared p;
  int status = kExitOk;
  if (!prepare_all(req, cache, p, out, err, &status, false)) return status;
  for (const auto& pj : p.jobs) out << pj->job().name << ": ok (" << pj->describe() << ")\n";
  return kExitOk;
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
