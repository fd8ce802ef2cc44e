#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <ostream>

#include "cl/device.hpp"
#include "cli/commands.hpp"
#include "cli/executor.hpp"
#include "cli/preamble.hpp"
#include "cli/progress.hpp"
#include "cli/summary.hpp"
#include "cli/supervisor.hpp"
#include "core/atomic_file.hpp"
#include "core/hash.hpp"
#include "core/interrupt.hpp"
#include "core/job_lock.hpp"
#include "run/kinds.hpp"
#include "run/run.hpp"
#include "run/sweep.hpp"
#include "strata/error.hpp"
#include "strata/version.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

// Each sampler's fitted slopes, and where the files went.
void print_sweep(std::ostream& out, const Plan& plan, const WrittenSweep& w,
                 const fs::path& out_dir) {
  const Job& job = plan.base;
  const fs::path base = out_dir / (job.name + ".sweep");
  for (const SweepSlope& sl : w.slopes) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%+.3f ± %.3f", sl.fit.slope, sl.fit.slope_stderr);
    out << job.name << " [" << sl.sampler << "]: " << sl.figure << " slope " << buf << " over "
        << sl.fit.points << " points";
    if (sl.values > 1) {
      // The median's slope, and how far the values' own slopes spread.
      std::snprintf(buf, sizeof buf, "%+.3f to %+.3f", sl.low, sl.high);
      out << " (of " << sl.values << " " << sl.value_name << "; each one's from " << buf << ")";
    }
    if (sl.expected) {
      std::snprintf(buf, sizeof buf, "%+g", *sl.expected);
      out << " (expected " << buf << ")";
    }
    out << "\n";
  }
  out << job.name << ": sweep -> " << base.string() << ".{csv,json,svg}\n";
}

// Thrown from a sweep's progress when it is asked to stop: a sweep runs
// whole, so a stopped one writes nothing.
struct SweepStopped {};

// `strata sweep`'s items: item i is plans[i]'s sweep, every sampler's
// kernels built for its largest point, run and written (or its shard's
// partial). Run by an executor, in a worker process unless --no-isolation.
class SweepWork : public Work {
 public:
  SweepWork(const std::vector<Plan>& plans, const RunRequest& req)
      : plans_(plans), req_(req), built_(plans.size()) {}

  BuildOutcome build(std::size_t i, Device& device, ProgramCache& cache,
                     std::ostream& err) override {
    BuildOutcome b;
    const Plan& plan = plans_[i];
    built_[i].clear();
    for (auto s : plan.samplers) {
      const std::string part = "its " + plan.sampler_name(s) + " sweep: ";
      auto pj = build_job(device, cache, plan.at(s, plan.ns.back()), req_, false, err, part);
      if (!pj) {
        built_[i].clear();
        return b;
      }
      // The kind says what it cannot run: a shard, or a point too small or
      // too large for it.
      std::string why = refusal(*pj, req_.shard);
      for (std::size_t k = 0; k < plan.ns.size() && why.empty(); ++k)
        why = pj->refusal(plan.at(s, plan.ns[k]));
      if (!why.empty() && b.refusal.empty()) b.refusal = part + why;
      pj->warm_up();
      built_[i].push_back(std::move(pj));
    }
    b.status = BuildOutcome::Status::Built;
    return b;
  }

  JobReport run(std::size_t i, Device& device, ProgramCache& cache,
                const std::function<bool()>& stop, bool& timed_out,
                const std::function<void(double)>& launched, std::ostream& out,
                std::ostream& err) override {
    const Plan& plan = plans_[i];
    JobReport rep{plan.base.name, "ok", NAN, NAN, plan.ns.back(), 0};
    if (built_[i].size() != plan.samplers.size() &&
        build(i, device, cache, err).status != BuildOutcome::Status::Built) {
      rep.status = "failed";
      return rep;
    }
    const auto t0 = std::chrono::steady_clock::now();
    LaunchClock clock(launched);
    // After each launch: a sign of life, and the place a stop is taken.
    auto after_launch = [&] {
      clock.tick();
      if (stop()) throw SweepStopped{};
    };
    try {
      if (!req_.shard)
        run_whole(i, device, out, after_launch);
      else
        run_shard_of(i, device, out, after_launch);
    } catch (const SweepStopped&) {
      const bool by_limit = timed_out && interrupt_signal() == 0;
      rep.status = by_limit ? "timed out" : "interrupted";
      char lim[32] = "";
      if (by_limit) std::snprintf(lim, sizeof lim, "%g", *time_limit_of(plan.base, req_));
      err << plan.base.name << ": "
          << (by_limit ? std::string("timed out (time limit ") + lim + " s)" : "interrupted")
          << "; nothing of its sweep was written (a sweep runs whole: run it again"
          << (by_limit ? ", with a larger time_limit or --time-limit" : "") << ")" << std::endl;
    } catch (const std::exception& e) {
      err << "error: sweep of job '" << plan.base.name << "' failed: " << e.what() << std::endl;
      rep.status = "failed";
    }
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    built_[i].clear();  // what the sweep holds on the device is not needed again
    return rep;
  }

  std::string kept_after_kill(std::size_t) const override {
    return "; nothing of its sweep was written (a sweep runs whole: run it again)";
  }

 private:
  template <class F>
  void run_whole(std::size_t i, Device& device, std::ostream& out, F& after_launch) {
    const Plan& plan = plans_[i];
    std::vector<Point> pts;
    for (std::size_t k = 0; k < plan.samplers.size(); ++k) {
      ProgressBar bar(plan.base.name + " [" + plan.sampler_name(plan.samplers[k]) + "]",
                      req_.progress && !req_.quiet);
      run_points(
          *built_[i][k], plan, plan.samplers[k],
          [&](std::uint64_t d, std::uint64_t t) {
            bar.update(d, t);
            after_launch();
          },
          pts);
    }
    const WrittenSweep w = write_sweep(req_.out_dir, plan, pts, device.info().name);
    if (!req_.quiet) print_sweep(out, plan, w, req_.out_dir);
    out.flush();
  }

  template <class F>
  void run_shard_of(std::size_t i, Device& device, std::ostream& out, F& after_launch) {
    const Plan& plan = plans_[i];
    const Shard& shard = *req_.shard;
    nlohmann::json parts = nlohmann::json::array();
    double seconds = 0;
    for (std::size_t k = 0; k < plan.samplers.size(); ++k)
      run_shard(*built_[i][k], plan, plan.samplers[k], shard, parts, &seconds,
                [&](std::uint64_t, std::uint64_t) { after_launch(); });
    nlohmann::json j = plan.describe();
    j["kind"] = "sweep";
    j["partial"] = true;
    j["name"] = plan.base.name;
    j["config"] = plan.base.file;
    j["sweep_hash"] = plan.hash();
    j["shard"] = {{"index", shard.index}, {"count", shard.count}};
    j["parts"] = parts;
    j["seconds"] = seconds;
    j["device"] = device.info().name;
    j["strata_version"] = kVersion;
    seal_json(j);  // strata merge refuses a partial sweep whose content has changed
    const fs::path path = req_.out_dir / (plan.base.name + ".sweep.json");
    write_file_atomic(path, j.dump(1) + "\n");
    if (!req_.quiet)
      out << plan.base.name << ": shard " << shard.str() << " of its sweep -> " << path.string()
          << " (join the shards with strata merge)" << std::endl;
  }

  const std::vector<Plan>& plans_;
  const RunRequest& req_;
  std::vector<std::vector<std::unique_ptr<PreparedJob>>> built_;
};

}  // namespace

int sweep_command(const SweepRequest& req, std::ostream& out, std::ostream& err) {
  // As for run: a signal while the kernels build runs nothing; one while a
  // sweep runs stops it (nothing of it written) and the rest are not run.
  InterruptGuard guard(req.run.isolate ? InterruptGuard::Mode::Counted
                                       : InterruptGuard::Mode::SecondSignalKills);
  // With counts on the command line a config needs no samples of its own.
  Overrides ov = req.run.overrides;
  if (!req.samples.empty()) ov.samples = req.samples.back();
  const std::optional<LoadedConfigs> lc = read_request_configs(req.run, ov, "sweeping", true, err);
  if (!lc) return kExitUsage;
  const bool keep_going = req.run.keep_going;
  std::size_t left_out = lc->issues.size();
  std::vector<Plan> plans;
  std::size_t bad = 0;
  for (const auto& j : lc->jobs) {
    std::string why;
    if (auto p = plan_for(j, req.samples, req.samplers, &why, req.run.shard))
      plans.push_back(*p);
    else {
      err << "error: " << j.file << ":" << j.line << ": job '" << j.name << "' " << why << "\n";
      ++bad;
    }
  }
  if (bad && (!keep_going || plans.empty())) {
    err << bad << " job" << (bad == 1 ? "" : "s") << " cannot be swept; nothing was run\n";
    return kExitUsage;
  }
  left_out += bad;
  std::vector<Job> jobs;  // each plan's job, for the executor's messages and time limits
  for (const auto& p : plans) jobs.push_back(p.base);
  SweepWork work(plans, req.run);
  std::unique_ptr<Executor> exec = req.run.isolate
                                       ? isolated_executor(jobs, work, req.run, out, err)
                                       : in_process_executor(jobs, work, req.run, out, err);
  if (!exec->open()) return exec->aborted() ? interrupt_exit_status() : kExitUsage;
  // Every kernel is built before anything runs.
  std::vector<std::size_t> ok;
  std::vector<JobReport> reports;
  bad = 0;
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const BuildOutcome b = exec->build(i);
    if (exec->aborted()) return interrupt_exit_status();
    const Job& j = plans[i].base;
    if (b.status != BuildOutcome::Status::Built || !b.refusal.empty()) {
      if (!b.refusal.empty())
        err << "error: " << j.file << ":" << j.line << ": job '" << j.name << "': " << b.refusal
            << "\n";
      std::string why = b.refusal.empty() ? "build error" : "refused";
      if (b.status == BuildOutcome::Status::Crashed)
        why = b.signal ? "build crashed (" + short_signal_name(b.signal) + ")" : "build crashed";
      else if (b.status == BuildOutcome::Status::TimedOut)
        why = "build timed out";
      reports.push_back({j.name, why, NAN, NAN, plans[i].ns.back(), 0});
      ++bad;
      continue;
    }
    ok.push_back(i);
  }
  if (bad && !keep_going) {
    err << bad << " job" << (bad == 1 ? "" : "s")
        << " could not be built or swept as asked; nothing was run (--keep-going sweeps the "
           "others)\n";
    return kExitUsage;
  }
  left_out += bad;
  if (interrupt_signal()) return interrupt_exit_status();
  if (!ensure_out_dir(req.run.out_dir, err)) return kExitUsage;
  // A shard's partial must not replace another shard's partial or a whole
  // sweep (whose CSV and SVG would then disagree with it).
  if (req.run.shard)
    for (std::size_t i : ok) {
      const fs::path path = req.run.out_dir / (plans[i].base.name + ".sweep.json");
      std::ifstream in(path);
      if (!in) continue;
      nlohmann::json old = nlohmann::json::parse(in, nullptr, false);
      const bool same_shard =
          is_sweep_partial(old) &&
          old["shard"].value("index", ~std::uint64_t{0}) == req.run.shard->index;
      if (!same_shard) {
        err << "error: " << path.string() << " holds "
            << (is_sweep_partial(old) ? "another shard's partial sweep" : "a sweep")
            << "; give each shard its own --out directory; nothing was run\n";
        return kExitUsage;
      }
    }

  // A job's lock, as run takes it: two sweeps (or a sweep and a run) of one
  // job never write into one out dir at once.
  std::vector<JobLock> locks;
  for (std::size_t i : ok) {
    std::string why;
    try {
      if (auto l = JobLock::take_or_explain(req.run.out_dir, plans[i].base.name, &why)) {
        locks.push_back(std::move(*l));
        continue;
      }
    } catch (const std::exception& e) {
      why = e.what();
    }
    err << "error: job '" << plans[i].base.name << "': " << why << "; nothing was run\n";
    return kExitUsage;
  }

  std::vector<JobReport> ran;
  for (std::size_t i : ok) {
    if (interrupt_signal() || exec->aborted()) {
      ran.push_back({plans[i].base.name, "not run", NAN, NAN, plans[i].ns.back(), 0});
      continue;
    }
    ran.push_back(exec->run(i));
  }
  exec.reset();  // the worker's last lines come before the summary
  ran.insert(ran.end(), reports.begin(), reports.end());
  bool all_ok = left_out == 0;
  for (const auto& r : ran) all_ok = all_ok && r.status == "ok";
  // A batch that went as planned says so in its lines; one that did not
  // says what became of each job.
  bool any_bad_run = false;
  for (const auto& r : ran) any_bad_run = any_bad_run || r.status != "ok";
  if (!req.run.quiet && any_bad_run) {
    out << "\n";
    print_summary(out, ran);
  }
  out.flush();
  return batch_exit_status(ran, all_ok);
}

std::vector<JoinedSweep> join_sweeps(
    const std::vector<std::pair<std::string, nlohmann::json>>& files, std::ostream& err,
    std::size_t* refused) {
  // read_partials has checked each name to be its job's, a valid one.
  std::map<std::string, std::vector<std::pair<std::string, nlohmann::json>>> byname;
  for (const auto& [f, j] : files) byname[j.at("name").get<std::string>()].emplace_back(f, j);
  std::vector<JoinedSweep> joined;
  for (auto& [name, parts] : byname) {
    try {
      JoinedSweep js;
      js.points = merge_sweep_parts(parts, js.plan);
      js.device = parts.front().second.value("device", "");
      joined.push_back(std::move(js));
    } catch (const std::exception& e) {
      err << "error: sweep of job '" << name << "': " << e.what() << "\n";
      ++*refused;
    }
  }
  return joined;
}

void write_joined_sweep(const JoinedSweep& s, const fs::path& out_dir, bool quiet,
                        std::ostream& out) {
  check_finite_points(s.plan, s.points);
  const WrittenSweep w = write_sweep(out_dir, s.plan, s.points, s.device);
  if (!quiet) print_sweep(out, s.plan, w, out_dir);
}

}  // namespace strata
