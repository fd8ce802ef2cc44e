// `strata compare`: one integrate job run with each sampler at the same
// samples and seed, in memory, and the efficiency table of how they did.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "cli/commands.hpp"
#include "cli/compare_table.hpp"
#include "cli/executor.hpp"
#include "cli/preamble.hpp"
#include "cli/progress.hpp"
#include "cli/summary.hpp"
#include "cli/supervisor.hpp"
#include "core/interrupt.hpp"
#include "core/text.hpp"
#include "run/batch_loop.hpp"
#include "run/run.hpp"
#include "strata/config.hpp"

namespace strata {
namespace {

const std::vector<Sampler> kIntegrateSamplers = {Sampler::Plain, Sampler::Stratified,
                                                 Sampler::Latin, Sampler::Sobol, Sampler::Vegas};

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// The job to compare: the one --job names, else the configs' only integrate
// job; nullptr, with why (and the fix), when there is none such.
const Job* pick_job(const std::vector<Job>& jobs, const std::string& name, std::string* why) {
  std::vector<std::string> all, integrals;
  for (const Job& j : jobs) {
    all.push_back(j.name);
    if (!j.is_render()) integrals.push_back(j.name);
  }
  const std::string render_why =
      "' is a render job: strata compare compares the samplers of integrate jobs (strata "
      "sweep --sampler independent,stratified,sobol compares a render's)";
  const auto is_grid = [](const Job& j) { return !j.is_render() && !j.integral().grid.empty(); };
  const auto grid_why = [](const Job& j) {
    return j.file + ":" + std::to_string(j.line) + ": job '" + j.name +
           "' is a grid of integrals, which strata compare does not take yet: compare one "
           "point's job (its values in params)";
  };
  if (!name.empty()) {
    for (const Job& j : jobs)
      if (j.name == name) {
        if (is_grid(j)) {
          *why = grid_why(j);
          return nullptr;
        }
        if (!j.is_render()) return &j;
        *why = j.file + ":" + std::to_string(j.line) + ": job '" + j.name + render_why;
        return nullptr;
      }
    const std::string hint = closest_key(name, all);
    *why = "--job: no job is named '" + printable(name) + "'" +
           (hint.empty() ? "" : " (did you mean '" + hint + "'?)") + "; the configs' jobs are " +
           joined(all);
    return nullptr;
  }
  if (integrals.size() == 1)
    for (const Job& j : jobs)
      if (j.name == integrals[0]) {
        if (!is_grid(j)) return &j;
        *why = grid_why(j);
        return nullptr;
      }
  if (integrals.empty())
    *why = "the configs hold no integrate job: job '" + all.front() + render_why;
  else
    *why = "the configs hold " + std::to_string(integrals.size()) +
           " integrate jobs; name the one to compare with --job: " + joined(integrals);
  return nullptr;
}

// Why the configs, read with this sampler, have no valid `job`: the
// problems found in its own table, in the words the config check uses.
std::string refusal_of(const std::vector<ConfigIssue>& issues, const Job& job) {
  const std::string table = "job[" + std::to_string(job.index) + "]";
  std::vector<std::string> reasons;
  for (const ConfigIssue& i : issues)
    if (i.file == job.file && (i.key == table || i.key.rfind(table + ".", 0) == 0))
      reasons.push_back(i.reason);
  // A problem outside the table (none is known to come from a sampler)
  // still says why.
  if (reasons.empty())
    for (const ConfigIssue& i : issues) reasons.push_back(i.str());
  std::string s;
  for (const auto& r : reasons) s += (s.empty() ? "" : "; ") + r;
  return s;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// `strata compare`'s items: item i is the job under one sampler, built and
// warmed up (so that its seconds are of sampling alone), then run in memory
// through the batch loop with no checkpoint: nothing is written. Run by an
// executor, in a worker process unless --no-isolation.
class CompareWork : public Work {
 public:
  CompareWork(const std::vector<Job>& jobs, const std::vector<std::string>& labels,
              const RunRequest& req)
      : jobs_(jobs), labels_(labels), req_(req), built_(jobs.size()) {}

  BuildOutcome build(std::size_t i, Device& device, ProgramCache& cache,
                     std::ostream& err) override {
    BuildOutcome b;
    std::string refused;
    built_[i] = build_job(device, cache, jobs_[i], req_, true, err, "", &refused);
    // A kind that refuses the job under this sampler refuses its row only.
    if (built_[i] || !refused.empty()) b.status = BuildOutcome::Status::Built;
    b.refusal = refused;
    return b;
  }

  JobReport run(std::size_t i, Device& device, ProgramCache& cache,
                const std::function<bool()>& stop, bool& timed_out,
                const std::function<void(double)>& launched, std::ostream&,
                std::ostream& err) override {
    const Job& job = jobs_[i];
    // What the run holds on the device goes with it, however it ends.
    std::unique_ptr<PreparedJob> pj = std::move(built_[i]);
    if (!pj) {  // a fresh worker, after another row's crash
      std::string refused;
      pj = build_job(device, cache, job, req_, true, err, "", &refused);
      if (!pj)
        throw std::runtime_error(refused.empty()
                                     ? "its kernels did not build in a fresh worker (why is above)"
                                     : refused);
    }
    ProgressBar bar(labels_[i], req_.progress);
    LoopOptions lo;
    lo.stop = stop;
    LaunchClock clock(launched);
    lo.progress = [&](std::uint64_t done, std::uint64_t total) {
      bar.update(done, total);
      clock.tick();
    };
    const LoopOutcome o = run_batches(*pj, lo);
    bar.finish();
    const Result& r = o.result;
    JobReport rep{labels_[i], "ok", NAN, NAN, job.samples, r.seconds};
    if (!r.complete) {
      // A stop with a signal pending is the signal's, even past the limit.
      const bool by_limit = timed_out && interrupt_signal() == 0;
      rep.status = by_limit ? "timed out" : "interrupted";
      err << labels_[i] << ": "
          << (by_limit ? "timed out (time limit " + fmt("%g", *time_limit_of(job, req_)) + " s)"
                       : std::string("interrupted"))
          << " after " << r.next_batch << " of " << pj->batches() << " batches" << std::endl;
      return rep;
    }
    if (r.estimate.used == 0) throw std::runtime_error("every sample was NaN or Inf; no estimate");
    if (const std::string why = nonfinite_result(r); !why.empty()) throw std::runtime_error(why);
    for (const auto& w : r.warnings) err << labels_[i] << ": warning: " << w << "\n";
    // A vegas job's samples are all its iterations'; an integral's, those drawn.
    rep.samples = r.vegas ? job.samples : r.estimate.used + r.estimate.nonfinite;
    rep.estimate = r.estimate.estimate;
    rep.standard_error = r.estimate.standard_error;
    if (r.components)
      for (const Estimate& c : r.components->components) {
        rep.estimates.push_back(c.estimate);
        rep.errors.push_back(c.standard_error);
      }
    if (r.vegas) {
      rep.chi2_dof = r.vegas->chi2_dof;
      rep.reliable = r.vegas->reliable;
    }
    err.flush();
    return rep;
  }

  std::string kept_after_kill(std::size_t) const override {
    return "; compare writes nothing, so nothing of it is kept";
  }

 private:
  const std::vector<Job>& jobs_;
  const std::vector<std::string>& labels_;
  const RunRequest& req_;
  std::vector<std::unique_ptr<PreparedJob>> built_;
};

}  // namespace

int compare_command(const CompareRequest& req, std::ostream& out, std::ostream& err) {
  // As for run: a signal while the kernels build runs nothing; one while a
  // sampler runs stops it, and the samplers after it are not run.
  InterruptGuard guard(req.run.isolate ? InterruptGuard::Mode::Counted
                                       : InterruptGuard::Mode::SecondSignalKills);
  RunRequest run = req.run;
  run.keep_going = false;  // one job: a config problem is the whole command's
  const std::optional<LoadedConfigs> lc =
      read_request_configs(run, run.overrides, "comparing", false, err);
  if (!lc) return kExitUsage;
  std::string why;
  const Job* picked = pick_job(lc->jobs, req.job, &why);
  if (!picked) {
    err << "error: " << why << "; nothing was run\n";
    return kExitUsage;
  }
  const Job job = *picked;

  // Each sampler's job is the config read with that sampler, as `strata run
  // --sampler` would read it: what the config check refuses of the pair is
  // that row's refusal, and the rest run with the samples and seed alike.
  const std::vector<Sampler>& samplers = req.samplers.empty() ? kIntegrateSamplers : req.samplers;
  std::vector<CompareRow> rows;
  std::vector<Job> jobs;            // the rows that may run, each its sampler's job
  std::vector<std::size_t> row_of;  // jobs[k] is row row_of[k]
  std::vector<std::string> labels;  // "name [sampler]", for lines and progress
  std::vector<Job> named;           // jobs under their labels: the executor's messages
  for (Sampler s : samplers) {
    CompareRow row;
    row.sampler = s;
    row.report = {job.name, "not run", NAN, NAN, 0, 0};
    Overrides ov = run.overrides;
    ov.sampler = s;
    const LoadedConfigs with = read_configs(run.configs, ov);
    const auto it = std::find_if(with.jobs.begin(), with.jobs.end(),
                                 [&](const Job& j) { return j.name == job.name; });
    if (it == with.jobs.end()) {
      row.report.status = "refused";
      row.report.why = refusal_of(with.issues, job);
    } else {
      row_of.push_back(rows.size());
      jobs.push_back(*it);
      labels.push_back(job.name + " [" + to_string(s) + "]");
      named.push_back(*it);
      named.back().name = labels.back();
    }
    rows.push_back(row);
  }

  CompareWork work(jobs, labels, run);
  // The executor names items by the jobs it is given, and only names them:
  // under their labels, its messages say which sampler crashed or timed out.
  std::unique_ptr<Executor> exec = run.isolate ? isolated_executor(named, work, run, out, err)
                                               : in_process_executor(named, work, run, out, err);
  std::vector<std::size_t> ready;  // indices into jobs
  if (!jobs.empty()) {
    // stdout holds the JSON alone with --json.
    if (!exec->open(!req.json)) return exec->aborted() ? interrupt_exit_status() : kExitUsage;
    // Every kernel is built before anything runs.
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      const BuildOutcome b = exec->build(k);
      if (exec->aborted()) return interrupt_exit_status();
      JobReport& rep = rows[row_of[k]].report;
      switch (b.status) {
        case BuildOutcome::Status::Built:
          if (b.refusal.empty()) {
            ready.push_back(k);
          } else {
            rep.status = "refused";
            rep.why = b.refusal;
          }
          break;
        case BuildOutcome::Status::Failed:
          rep.status = "build error";
          rep.why = "its kernel does not build (the compiler's log is above)";
          break;
        case BuildOutcome::Status::Crashed:
          rep.status =
              b.signal ? "build crashed (" + short_signal_name(b.signal) + ")" : "build crashed";
          break;
        case BuildOutcome::Status::TimedOut:
          rep.status = "build timed out";
          break;
      }
    }
  }
  if (ready.empty()) {
    // Nothing can run: the job or the samplers asked for are the problem.
    for (const CompareRow& r : rows)
      err << "error: " << job.file << ":" << job.line << ": job '" << job.name << "' with sampler "
          << to_string(r.sampler) << ": " << r.report.status
          << (r.report.why.empty() ? "" : ": " + r.report.why) << "\n";
    err << "no sampler can run job '" << job.name << "'; nothing was run\n";
    return kExitUsage;
  }
  if (interrupt_signal()) return interrupt_exit_status();

  for (std::size_t k : ready) {
    CompareRow& row = rows[row_of[k]];
    if (interrupt_signal() || exec->aborted()) continue;  // stays "not run"
    row.report = exec->run(k);
    // The executor's report carries the label; the row names the sampler.
    row.report.name = job.name;
  }
  exec.reset();  // the worker's last lines come before the table
  rank_rows(rows);
  const CompareJob facts{job.integral().components, job.integral().exact,
                         job.integral().exact_components};
  if (req.json) {
    out << compare_json(rows, facts).dump(1) << "\n";
  } else {
    const std::uint64_t asked = job.requested_samples ? job.requested_samples : job.samples;
    out << job.name << " (" << job.file << "): " << asked << " samples, seed " << job.seed << ", "
        << to_string(job.integral().precision) << " precision";
    if (job.integral().components > 1)
      out << ", " << job.integral().components
          << " components (efficiency: the median over them, with the least and the most)";
    out << "\n";
    print_compare_table(out, rows, facts);
  }
  out.flush();
  // Rows refused by their sampler are the comparison's answer, not a failure.
  std::vector<JobReport> ran;
  bool all_ok = true;
  for (const CompareRow& r : rows) {
    if (r.report.status == "refused") continue;
    ran.push_back(r.report);
    all_ok = all_ok && r.report.status == "ok";
  }
  return batch_exit_status(ran, all_ok);
}

}  // namespace strata
