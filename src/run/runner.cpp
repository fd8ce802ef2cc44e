#include "run/runner.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "core/checkpoint.hpp"
#include "cl/device.hpp"
#include "strata/error.hpp"
#include "core/exact_json.hpp"
#include "integrate/integrator.hpp"
#include "core/interrupt.hpp"
#include "cl/program_cache.hpp"
#include "cli/progress.hpp"
#include "strata/result.hpp"
#include "cli/summary.hpp"
#include "integrate/vegas_integrator.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// What run and check share: configs read, device open, kernels built.
struct Prepared {
  std::optional<Device> device;
  std::vector<PreparedJob> jobs;
  std::vector<JobReport> refused;  // jobs that will not run (build errors)
  std::size_t config_errors = 0;
};

// False (with *status set and the reason printed) when nothing may run.
// With keep_going, bad configs and kernels are reported and left out.
bool prepare_all(const RunRequest& req, ProgramCache& cache, Prepared& p, std::ostream& out,
                 std::ostream& err, int* status, bool warm) {
  LoadedConfigs lc = read_configs(req.configs, req.overrides);
  for (const auto& i : lc.issues) err << "error: " << i.str() << "\n";
  p.config_errors = lc.issues.size();
  if (!lc.issues.empty()) {
    err << lc.issues.size() << " config error" << (lc.issues.size() == 1 ? "" : "s");
    if (!req.keep_going || lc.jobs.empty()) {
      err << "; nothing was run"
          << (req.keep_going || !warm ? "" : " (--keep-going runs the valid jobs)") << "\n";
      *status = kExitUsage;
      return false;
    }
    err << "; running the " << lc.jobs.size() << " valid job" << (lc.jobs.size() == 1 ? "" : "s")
        << " (--keep-going)\n";
  }
  try {
    p.device.emplace(Device::open(req.device));
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    *status = kExitUsage;
    return false;
  }
  if (!req.quiet) out << "device: " << p.device->info().name << "\n";
  for (const auto& j : lc.jobs) {
    try {
      p.jobs.push_back(prepare(*p.device, cache, j));
      if (warm) warm_up(*p.device, p.jobs.back(), req.work_group_size);
    } catch (const BuildError& e) {
      err << "error: " << j.file << ":" << j.integrand_line << ": job[" << j.index
          << "].integrand: " << e.what() << "; the compiler said:\n"
          << e.log() << "\n";
      p.refused.push_back({j.name, "build error", NAN, NAN, j.samples, 0});
    } catch (const std::exception& e) {
      err << "error: " << j.file << ":" << j.line << ": job '" << j.name << "': " << e.what()
          << "\n";
      p.refused.push_back({j.name, "build error", NAN, NAN, j.samples, 0});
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

// A job's checkpoint to resume from, if it has one that fits. Throws
// std::runtime_error (with the fix) for one that must not be used.
std::optional<Checkpoint> find_checkpoint(const RunRequest& req, const Job& job,
                                          const std::string& shard) {
  const fs::path path = checkpoint_path(req.out_dir, job.name);
  std::error_code ec;
  if (!fs::exists(path, ec) || req.restart) return std::nullopt;
  const std::string fix = "; delete it, or run with --restart to start this job afresh";
  Checkpoint c;
  try {
    c = read_checkpoint(path);
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + " is refused: " + e.what() + fix);
  }
  if (c.name != job.name || c.config_hash != job.hash())
    throw std::runtime_error("checkpoint " + path.string() + " was written for config hash " +
                             c.config_hash + ", but job '" + job.name + "' now has hash " +
                             job.hash() + " (its config, seed or samples changed)" + fix);
  if (c.shard != shard)
    throw std::runtime_error(
        "checkpoint " + path.string() + " belongs to " +
        (c.shard.empty() ? std::string("an unsharded run") : "shard " + c.shard) + ", not to " +
        (shard.empty() ? "an unsharded run" : "shard " + shard) + fix);
  return c;
}

// A shard's partial result must not replace another shard's: each shard
// writes <out>/<name>.json, so shards need out dirs of their own.
void check_partial_target(const RunRequest& req, const Job& job) {
  const fs::path path = req.out_dir / (job.name + ".json");
  std::ifstream in(path);
  if (!in || !req.shard) return;
  try {
    const auto r = nlohmann::json::parse(in);
    if (r.value("partial", false) && r.contains("shard") &&
        r["shard"].value("index", std::uint64_t{0}) != req.shard->index)
      throw std::runtime_error(path.string() + " holds the partial result of shard " +
                               std::to_string(r["shard"]["index"].get<std::uint64_t>()) + "/" +
                               std::to_string(r["shard"]["count"].get<std::uint64_t>()) +
                               "; give each shard its own --out directory");
  } catch (const nlohmann::json::exception&) {
    // Not a partial result: an ordinary result is replaced as usual.
  }
}

struct JobRun {
  const RunRequest& req;
  Device& device;
  std::ostream& out;
  std::ostream& err;
};

void print_outcome(const JobRun& ctx, const Job& job, const Estimate& e, double seconds,
                   std::uint64_t samples) {
  ctx.out << job.name << ": " << fmt("%.10g", e.estimate) << " ± " << fmt("%.3g", e.stderr_);
  if (job.exact) {
    ctx.out << " (error " << fmt("%.3g", e.estimate - *job.exact);
    if (e.stderr_ > 0)
      ctx.out << ", " << fmt("%.2f", std::abs(e.estimate - *job.exact) / e.stderr_) << " σ";
    ctx.out << ")";
  }
  ctx.out << "  " << samples << " samples in " << fmt("%.3f", seconds) << " s ("
          << fmt("%.3g", samples / seconds) << "/s)";
  if (ctx.req.shard) ctx.out << ", shard " << ctx.req.shard->str() << " (partial)";
  if (e.nonfinite) ctx.out << ", " << e.nonfinite << " NaN/Inf samples left out";
}

// A vegas job runs whole: its iterations train one another, so it neither
// shards nor checkpoints; an interrupted one starts again from the first.
JobReport run_vegas_job(const JobRun& ctx, const PreparedJob& pj) {
  const Job& job = pj.job;
  const RunRequest& req = ctx.req;
  ProgressBar bar(job.name, req.progress && !req.quiet);
  RunOptions ro;
  ro.work_group_size = req.work_group_size;
  ro.progress = [&](std::uint64_t d, std::uint64_t t) { bar.update(d, t); };
  ro.after_launch = [&](std::uint64_t, const Reducer&) { return !interrupt_signal(); };
  VegasOutcome o = run_vegas(ctx.device, pj, ro);
  bar.finish();
  JobReport rep{job.name, "ok", o.estimate.estimate, o.estimate.stderr_, job.samples, o.seconds};
  if (!o.complete) {
    rep.status = "interrupted";
    ctx.err << job.name << ": interrupted after " << o.iterations.size() << " of "
            << job.vegas.total_iterations()
            << " vegas iterations; nothing was saved (a vegas job runs whole: run it again to "
               "start afresh)\n";
    return rep;
  }
  if (o.estimate.used == 0) throw std::runtime_error("every sample was NaN or Inf; no estimate");
  RunInfo info = run_info(pj, ctx.device.info());
  info.seconds = o.seconds;
  nlohmann::json r = result_json(job, o.estimate, info);
  add_vegas_fields(r, job, o);
  const auto path = write_result(req.out_dir, job.name, r);
  if (!req.quiet) {
    print_outcome(ctx, job, o.estimate, o.seconds, job.samples);
    ctx.out << ", χ²/dof " << fmt("%.2f", o.average.chi2_dof)
            << (o.reliable ? "" : " (NOT RELIABLE: see warnings)") << " -> " << path.string()
            << "\n";
  }
  return rep;
}

JobReport run_job(const JobRun& ctx, const PreparedJob& pj, const std::optional<Checkpoint>& from) {
  const Job& job = pj.job;
  const RunRequest& req = ctx.req;
  if (job.sampler == Sampler::Vegas) return run_vegas_job(ctx, pj);
  const std::uint64_t batches = job.batches();
  const std::uint64_t first = req.shard ? req.shard->first_batch(batches) : 0;
  const std::uint64_t end = req.shard ? req.shard->end_batch(batches) : batches;

  Checkpoint ck;
  ck.name = job.name;
  ck.config_hash = job.hash();
  ck.shard = req.shard ? req.shard->str() : "";
  ck.next_batch = first;
  if (from) {
    ck = *from;
    ++ck.resumes;
    if (!req.quiet)
      ctx.out << job.name << ": resuming from its checkpoint at batch " << ck.next_batch << " of "
              << end << "\n";
  }
  const fs::path ck_path = checkpoint_path(req.out_dir, job.name);
  const double prior_seconds = ck.seconds;

  ProgressBar bar(job.name, req.progress && !req.quiet);
  RunOptions ro;
  ro.work_group_size = req.work_group_size;
  ro.first_batch = ck.next_batch;
  ro.end_batch = end;
  ro.progress = [&](std::uint64_t d, std::uint64_t t) { bar.update(d, t); };
  if (req.shard)
    ro.on_batch = [&](std::uint64_t, const BatchRecord& r) { ck.records.push_back(r); };
  if (job.has_target()) ro.stop_after_batch = [&](const Reducer& r) { return target_met(job, r); };
  const auto t0 = Clock::now();
  auto last_save = t0;
  ro.after_launch = [&](std::uint64_t next, const Reducer& r) {
    if (interrupt_signal()) return false;
    const auto now = Clock::now();
    if (req.checkpoint_interval > 0 &&
        std::chrono::duration<double>(now - last_save).count() >= req.checkpoint_interval) {
      ck.next_batch = next;
      ck.state = r.state();
      ck.seconds = prior_seconds + std::chrono::duration<double>(now - t0).count();
      write_checkpoint(ck_path, ck);
      last_save = now;
    }
    return true;
  };
  IntegrateOutcome o = run_integrate(ctx.device, pj, ro, Reducer(ck.state));
  bar.finish();
  ck.next_batch = o.next_batch;
  ck.state = o.reducer.state();
  ck.seconds = prior_seconds + o.seconds;

  JobReport rep{job.name,
                "ok",
                o.estimate.estimate,
                o.estimate.stderr_,
                o.estimate.used + o.estimate.nonfinite,
                ck.seconds};
  if (!o.complete) {
    write_checkpoint(ck_path, ck);
    rep.status = "interrupted";
    ctx.err << job.name << ": interrupted at batch " << o.next_batch << " of " << end
            << "; checkpoint saved to " << ck_path.string()
            << " (run the same command again to resume)\n";
    return rep;
  }
  if (o.estimate.used == 0 && end > first)
    throw std::runtime_error("every sample was NaN or Inf; no estimate");

  RunInfo info = run_info(pj, ctx.device.info());
  info.seconds = ck.seconds;
  info.resumes = ck.resumes;
  info.converged = target_met(job, o.reducer);
  nlohmann::json r = result_json(job, o.estimate, info);
  if (req.shard) {
    r["partial"] = true;
    r["shard"] = {{"index", req.shard->index},
                  {"count", req.shard->count},
                  {"first_batch", first},
                  {"end_batch", end}};
    r["job"] = job.resolved();
    r["records"] = records_json(ck.records);
  }
  const auto path = write_result(req.out_dir, job.name, r);
  std::error_code ec;
  fs::remove(ck_path, ec);
  if (!req.quiet) {
    print_outcome(ctx, job, o.estimate, o.seconds, rep.samples);
    ctx.out << " -> " << path.string() << "\n";
  }
  return rep;
}

}  // namespace

ProgramCache program_cache_for(const RunRequest& req) {
  if (req.cache_dir == "<default>") return ProgramCache(ProgramCache::default_dir());
  return ProgramCache(req.cache_dir);
}

bool ensure_out_dir(const fs::path& dir, std::ostream& err) {
  try {
    fs::create_directories(dir);
    const auto probe = dir / ".strata-write-test";
    std::FILE* f = std::fopen(probe.c_str(), "w");
    if (!f) throw std::runtime_error(std::strerror(errno));
    std::fclose(f);
    fs::remove(probe);
    return true;
  } catch (const std::exception& e) {
    err << "error: cannot write results to " << dir.string() << ": " << e.what()
        << "; nothing was run\n";
    return false;
  }
}

int run_command(const RunRequest& req, std::ostream& out, std::ostream& err) {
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
    try {
      if (req.shard && p.jobs[i].job.sampler == Sampler::Vegas)
        throw std::runtime_error(
            "a vegas job cannot be sharded: each iteration trains the next; run it whole, or "
            "shard a job with another sampler");
      if (req.shard && p.jobs[i].job.has_target())
        throw std::runtime_error(
            "a job with a target error cannot be sharded: where it stops depends on every "
            "batch before; run it whole, or drop target_rel_error/target_abs_error");
      check_partial_target(req, p.jobs[i].job);
      resume[i] = find_checkpoint(req, p.jobs[i].job, req.shard ? req.shard->str() : "");
    } catch (const std::exception& e) {
      err << "error: job '" << p.jobs[i].job.name << "': " << e.what() << "\n";
      skip[i] = true;
      ++refused;
    }
  }
  if (refused && !req.keep_going) {
    err << refused << " job" << (refused == 1 ? "" : "s")
        << " refused; nothing was run (--keep-going runs the others)\n";
    return kExitUsage;
  }

  InterruptGuard guard;
  JobRun ctx{req, *p.device, out, err};
  for (std::size_t i = 0; i < p.jobs.size(); ++i) {
    const Job& job = p.jobs[i].job;
    if (skip[i]) {
      reports.push_back({job.name, "refused", NAN, NAN, job.samples, 0});
      continue;
    }
    if (interrupt_signal()) {
      reports.push_back({job.name, "not run", NAN, NAN, job.samples, 0});
      continue;
    }
    try {
      reports.push_back(run_job(ctx, p.jobs[i], resume[i]));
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
  for (const auto& pj : p.jobs)
    out << pj.job.name << ": ok (" << pj.job.samples << " samples in "
        << (pj.job.sampler == Sampler::Vegas
                ? std::to_string(pj.job.vegas.warmup) + " warm-up and " +
                      std::to_string(pj.job.vegas.iterations) + " averaged iterations"
                : std::to_string(pj.job.batches()) + " batches")
        << ", " << to_string(pj.job.sampler) << ", " << to_string(pj.job.precision) << ", "
        << (pj.width > 1 ? std::to_string(pj.width) + " lanes" : std::string("scalar")) << ")\n";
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
