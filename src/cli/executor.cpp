#include "cli/executor.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <ostream>

#include "cl/device.hpp"
#include "cli/preamble.hpp"
#include "cli/progress.hpp"
#include "core/checkpoint.hpp"
#include "core/interrupt.hpp"
#include "run/run.hpp"

namespace strata {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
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
  if (r.grid) {
    out << job.name << ": a grid of " << r.grid->points.size() << " points, "
        << job.integral().grid.point_samples
        << " samples each, " << samples << " in " << fmt("%.3f", r.seconds) << " s ("
        << fmt("%.3g", samples / r.seconds) << "/s)";
    if (req.shard) out << ", shard " << req.shard->str() << " (partial)";
    if (e.nonfinite) out << ", " << e.nonfinite << " NaN/Inf samples left out";
    return;
  }
  if (r.components) {
    // One line for the run, then one per component.
    out << job.name << ": " << r.components->components.size() << " components, " << samples
        << " samples in " << fmt("%.3f", r.seconds) << " s (" << fmt("%.3g", samples / r.seconds)
        << "/s)";
    if (req.shard) out << ", shard " << req.shard->str() << " (partial)";
    if (e.nonfinite) out << ", " << e.nonfinite << " NaN/Inf samples left out";
    for (std::size_t k = 0; k < r.components->components.size(); ++k) {
      const Estimate& c = r.components->components[k];
      out << "\n  [" << k << "] " << fmt("%.10g", c.estimate) << " ± "
          << fmt("%.3g", c.standard_error);
      const std::vector<double>& exact = job.integral().exact_components;
      if (k < exact.size()) {
        out << " (error " << fmt("%.3g", c.estimate - exact[k]);
        if (c.standard_error > 0)
          out << ", " << fmt("%.2f", std::abs(c.estimate - exact[k]) / c.standard_error) << " σ";
        out << ")";
      }
    }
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
                  std::optional<double> limit, const std::function<bool()>& stop,
                  const bool& timed_out_flag, const std::function<void(double)>& launched,
                  std::ostream& out, std::ostream& err) {
  const Job& job = pj.job();
  if (from && !req.quiet)
    out << job.name << ": resuming from its checkpoint at batch " << from->next_batch << " of "
        << (req.shard ? req.shard->end_batch(pj.batches()) : pj.batches()) << std::endl;
  ProgressBar bar(job.name, req.progress && !req.quiet, job.is_render() ? "paths" : "samples");
  RunSettings s;
  s.out_dir = req.out_dir;
  s.shard = req.shard;
  s.checkpoint_interval = req.checkpoint_interval;
  s.stop = stop;
  LaunchClock clock(launched);
  s.progress = [&](std::uint64_t d, std::uint64_t t) {
    bar.update(d, t);
    clock.tick();
  };
  const JobRun run = run_job(pj, s, from);
  bar.finish();
  const Result& r = run.result;
  // A vegas job's samples are all its iterations'; an integral's, those drawn.
  const std::uint64_t samples = r.vegas ? job.samples : r.estimate.used + r.estimate.nonfinite;
  JobReport rep{job.name, "ok", r.estimate.estimate, r.estimate.standard_error, samples, r.seconds};
  if (r.vegas) {
    rep.chi2_dof = r.vegas->chi2_dof;
    rep.reliable = r.vegas->reliable;
  }
  if (!r.complete) {
    // A stop with a signal pending is the signal's, even past the limit.
    const bool timed_out = timed_out_flag && interrupt_signal() == 0;
    rep.status = timed_out ? "timed out" : "interrupted";
    const std::string what =
        timed_out ? "timed out (time limit " + fmt("%g", *limit) + " s)" : "interrupted";
    if (!run.checkpoint.empty()) {
      err << job.name << ": " << what << " at batch " << r.next_batch << " of " << run.end
          << "; checkpoint saved to " << run.checkpoint.string()
          << " (run the same command again to resume"
          << (timed_out ? ", with a larger time_limit or --time-limit" : "") << ")\n";
    } else {
      // Nothing saved (vegas): there is no estimate to show either.
      rep.estimate = rep.standard_error = NAN;
      err << job.name << ": " << what << " after " << r.next_batch << " of " << pj.batches()
          << " vegas iterations; nothing was saved (a vegas job runs whole: run it again to "
             "start afresh"
          << (timed_out ? ", with a larger time_limit or --time-limit" : "") << ")\n";
    }
    err.flush();
    return rep;
  }
  if (!req.quiet) {
    print_outcome(out, req, r, samples);
    out << " -> " << run.written.string() << std::endl;
  }
  return rep;
}

class JobWork : public Work {
 public:
  JobWork(const std::vector<Job>& jobs, const RunRequest& req, bool warm)
      : jobs_(jobs), req_(req), warm_(warm), built_(jobs.size()) {}

  BuildOutcome build(std::size_t i, Device& device, ProgramCache& cache,
                     std::ostream& err) override {
    BuildOutcome b;
    built_[i] = build_job(device, cache, jobs_[i], req_, warm_, err);
    if (!built_[i]) return b;
    b.status = BuildOutcome::Status::Built;
    b.refusal = refusal(*built_[i], req_.shard);
    b.describe = built_[i]->describe();
    return b;
  }

  JobReport run(std::size_t i, Device& device, ProgramCache& cache,
                const std::function<bool()>& stop, bool& timed_out,
                const std::function<void(double)>& launched, std::ostream& out,
                std::ostream& err) override {
    const Job& job = jobs_[i];
    if (!built_[i]) built_[i] = build_job(device, cache, job, req_, warm_, err);
    if (!built_[i]) {
      JobReport r{job.name, "failed", NAN, NAN, job.samples, 0};
      r.why = "its kernels did not build in a fresh worker process (why is above)";
      return r;
    }
    const auto from =
        find_checkpoint(req_.out_dir, job, req_.shard ? req_.shard->str() : "", req_.restart);
    JobReport r = run_one(*built_[i], req_, from, time_limit_of(job, req_), stop, timed_out,
                          launched, out, err);
    // What the run holds on the device is not needed again.
    built_[i].reset();
    return r;
  }

  std::string kept_after_kill(std::size_t i) const override {
    const Job& job = jobs_[i];
    const std::filesystem::path ck = checkpoint_path(req_.out_dir, job.name);
    std::error_code ec;
    if (!job.is_render() && job.sampler == Sampler::Vegas)
      return "; nothing was saved (a vegas job runs whole: run it again to start afresh)";
    if (std::filesystem::exists(ck, ec))
      return "; its last checkpoint stays in " + ck.string() +
             " (run the same command again to resume from it)";
    return "; it had saved no checkpoint";
  }

 private:
  const std::vector<Job>& jobs_;
  const RunRequest& req_;
  bool warm_;
  std::vector<std::unique_ptr<PreparedJob>> built_;
};

class InProcess : public Executor {
 public:
  InProcess(const std::vector<Job>& jobs, Work& work, const RunRequest& req, std::ostream& out,
            std::ostream& err, std::function<void(double)> launched)
      : jobs_(jobs), work_(work), req_(req), out_(out), err_(err),
        launched_(std::move(launched)), cache_(program_cache_for(req)) {}

  bool open(bool announce) override {
    std::ostream silent(nullptr);
    device_ = open_request_device(req_, announce ? out_ : silent, err_);
    out_.flush();
    return device_.has_value();
  }

  BuildOutcome build(std::size_t i) override { return work_.build(i, *device_, cache_, err_); }

  JobReport run(std::size_t i) override {
    const Job& job = jobs_[i];
    const std::optional<double> limit = time_limit_of(job, req_);
    const auto t0 = std::chrono::steady_clock::now();
    bool timed_out = false;
    const std::function<bool()> stop = [&] {
      if (interrupt_signal() != 0) return true;
      if (limit && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >=
                       *limit)
        timed_out = true;
      return timed_out;
    };
    try {
      return work_.run(i, *device_, cache_, stop, timed_out, launched_, out_, err_);
    } catch (const std::exception& e) {
      err_ << "error: job '" << job.name << "' failed: " << e.what() << std::endl;
      JobReport r{job.name, "failed", NAN, NAN, job.samples, 0};
      r.why = e.what();
      return r;
    }
  }

 private:
  const std::vector<Job>& jobs_;
  Work& work_;
  const RunRequest& req_;
  std::ostream &out_, &err_;
  std::function<void(double)> launched_;
  ProgramCache cache_;
  std::optional<Device> device_;
};

}  // namespace

std::optional<double> time_limit_of(const Job& job, const RunRequest& req) {
  return req.time_limit ? req.time_limit : job.time_limit;
}

std::unique_ptr<Work> job_work(const std::vector<Job>& jobs, const RunRequest& req, bool warm) {
  return std::make_unique<JobWork>(jobs, req, warm);
}

std::unique_ptr<Executor> in_process_executor(const std::vector<Job>& jobs, Work& work,
                                              const RunRequest& req, std::ostream& out,
                                              std::ostream& err,
                                              std::function<void(double)> launched) {
  return std::make_unique<InProcess>(jobs, work, req, out, err, std::move(launched));
}

}  // namespace strata
