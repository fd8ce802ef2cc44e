#include "run/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <tuple>

#include "config/render_names.hpp"
#include "core/atomic_file.hpp"
#include "core/exact_json.hpp"
#include "core/fit.hpp"
#include "core/hash.hpp"
#include "core/plot.hpp"
#include "run/batch_loop.hpp"
#include "run/integrity.hpp"
#include "run/kinds.hpp"
#include "run/parts.hpp"
#include "run/render_sweep.hpp"
#include "run/result_json.hpp"
#include "run/run.hpp"
#include "run/values_sweep.hpp"
#include "strata/config.hpp"
#include "strata/error.hpp"
#include "strata/version.hpp"

namespace strata {

namespace fs = std::filesystem;

// Why a job cannot be swept, or its plan.
std::string Plan::hash() const { return hex64(fnv1a64(describe().dump())); }

std::string Plan::sampler_name(Sampler s) const {
  const char* render = base.is_render() ? render_sampler_name(s) : nullptr;
  return render ? render : to_string(s);
}

std::optional<Plan> plan_for(const Job& job, const std::vector<std::uint64_t>& samples,
                             const std::vector<Sampler>& samplers, std::string* why,
                             const std::optional<Shard>& shard) {
  if (shard && job.is_render()) {
    *why = "is a render, whose sweeps cannot be sharded yet; run it whole, without --shard";
    return std::nullopt;
  }
  if (sweeps_many_values(job) &&
      std::find(samplers.begin(), samplers.end(), Sampler::Vegas) != samplers.end()) {
    *why = std::string("is ") + (job.integral().grid.empty() ? "vector-valued" : "a grid") +
           ", which vegas does not run yet: sweep the other samplers";
    return std::nullopt;
  }
  if (job.has_target()) {
    *why =
        "has a target error, but a sweep sets its own sample counts; drop "
        "target_rel_error/target_abs_error for the sweep";
    return std::nullopt;
  }
  Plan p;
  p.base = job;
  p.ns = samples.empty() ? job.sweep_samples : samples;
  if (p.ns.empty()) {
    *why = job.is_render() ? "has no spp to sweep over: give --spp (e.g. 1:1024:x4)"
                           : "has no sample counts to sweep over: give --samples (e.g. "
                             "1e3:1e7:x10) or a [job.sweep] table with samples";
    return std::nullopt;
  }
  p.samplers = !samplers.empty()             ? samplers
               : !job.sweep_samplers.empty() ? job.sweep_samplers
                                             : std::vector<Sampler>{job.sampler};
  if (job.is_render()) {
    p.batch = job.batch;
    if (!check_render_plan(p, why)) return std::nullopt;
    return p;
  }
  // The smallest N still gets 16 batches to estimate its error from.
  p.batch = job.batch_given ? job.batch : default_batch(p.ns[0]);
  return p;
}

nlohmann::json fit_json(const SlopeFit& f) {
  return {{"slope", num(f.slope)},
          {"slope_stderr", num(f.slope_stderr)},
          {"intercept", num(f.intercept)},
          {"points", f.points}};
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

namespace {

// The fitted slope of a sampler's stderr (or |error|) against N.
SlopeFit fit_of(const std::vector<Point>& pts, Sampler s, const std::optional<double>& exact) {
  std::vector<double> x, y;
  for (const auto& p : pts)
    if (p.sampler == s) {
      x.push_back(static_cast<double>(p.samples));
      y.push_back(exact ? std::abs(p.e.estimate - *exact) : p.e.standard_error);
    }
  return fit_loglog(x, y);
}

}  // namespace

Point sweep_point(Sampler s, std::uint64_t samples, std::uint64_t batch, const Result& r,
                  double seconds) {
  return Point{s, samples, batch, r.estimate, seconds, {}, r.components, r.grid};
}

WrittenSweep write_sweep(const fs::path& out_dir, const Plan& plan, const std::vector<Point>& pts,
                         const std::string& device) {
  if (plan.base.is_render()) return write_render_sweep(out_dir, plan, pts, device);
  if (sweeps_many_values(plan.base)) return write_values_sweep(out_dir, plan, pts, device);
  const Job& job = plan.base;
  std::vector<SweepSlope> slopes;
  std::ostringstream csv;
  csv << "sampler,samples,batch,batches,estimate,stderr,error,seconds\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& p : pts) {
    const double error = job.integral().exact ? p.e.estimate - *job.integral().exact : NAN;
    csv << to_string(p.sampler) << "," << p.samples << "," << p.batch << "," << p.e.batches << ","
        << csv_number(p.e.estimate) << "," << csv_number(p.e.standard_error) << ","
        << csv_number(error) << "," << csv_number(p.seconds) << "\n";
    rows.push_back({{"sampler", to_string(p.sampler)},
                    {"samples", p.samples},
                    {"batch", p.batch},
                    {"batches", p.e.batches},
                    {"estimate", num(p.e.estimate)},
                    {"stderr", num(p.e.standard_error)},
                    {"ci95", {num(p.e.ci95_lo), num(p.e.ci95_hi)}},
                    {"error", num(error)},
                    {"nonfinite", p.e.nonfinite},
                    {"seconds", num(p.seconds)}});
  }
  nlohmann::json fits = nlohmann::json::object();
  LogLogPlot plot;
  plot.title = job.name + ": error against samples";
  plot.xlabel = "samples N";
  plot.ylabel =
      job.integral().exact ? "standard error (solid), |error| (dashed)" : "standard error";
  plot.reference_slope = -0.5;
  for (auto s : plan.samplers) {
    const SlopeFit se_fit = fit_of(pts, s, std::nullopt);
    SweepSlope sl;
    sl.sampler = to_string(s);
    sl.figure = "stderr";
    sl.fit = se_fit;
    slopes.push_back(sl);
    nlohmann::json f = fit_json(se_fit);
    if (job.integral().exact) f["error"] = fit_json(fit_of(pts, s, job.integral().exact));
    fits[to_string(s)] = f;
    PlotSeries se{std::string(to_string(s)) + ": stderr", {}, {}, false, true};
    PlotSeries er{std::string(to_string(s)) + ": |error|", {}, {}, true, true};
    for (const auto& p : pts)
      if (p.sampler == s) {
        se.x.push_back(static_cast<double>(p.samples));
        se.y.push_back(p.e.standard_error);
        if (job.integral().exact) {
          er.x.push_back(static_cast<double>(p.samples));
          er.y.push_back(std::abs(p.e.estimate - *job.integral().exact));
        }
      }
    plot.series.push_back(se);
    if (job.integral().exact) plot.series.push_back(er);
  }
  nlohmann::json j = integral_sweep_json(plan, std::move(rows), std::move(fits), device);
  if (job.integral().exact) j["exact"] = *job.integral().exact;
  return write_sweep_files(out_dir, job.name, csv.str(), plot, std::move(j),
                           std::move(slopes));
}

nlohmann::json integral_sweep_json(const Plan& plan, nlohmann::json rows, nlohmann::json fits,
                                   const std::string& device) {
  const Job& job = plan.base;
  return {{"name", job.name},
          {"config", job.file},
          {"config_hash", job.hash()},
          {"sweep_hash", plan.hash()},
          {"dims", job.integral().dims},
          {"seed", job.seed},
          {"precision", to_string(job.integral().precision)},
          {"samples", plan.ns},
          {"points", std::move(rows)},
          {"fits", std::move(fits)},
          {"device", device},
          {"strata_version", kVersion}};
}

WrittenSweep write_sweep_files(const fs::path& out_dir, const std::string& name,
                               const std::string& csv, const LogLogPlot& plot, nlohmann::json j,
                               std::vector<SweepSlope> slopes) {
  const fs::path base = out_dir / (name + ".sweep");
  write_file_atomic(base.string() + ".csv", csv);
  write_file_atomic(base.string() + ".svg", render_loglog_svg(plot));
  write_file_atomic(base.string() + ".json", j.dump(2) + "\n");
  return {std::move(j), std::move(slopes)};
}

void check_finite_points(const Plan& plan, const std::vector<Point>& pts, std::size_t first) {
  for (std::size_t k = first; k < pts.size(); ++k) {
    Result r;
    r.job = plan.at(pts[k].sampler, pts[k].samples);
    r.estimate = pts[k].e;
    r.components = pts[k].components;
    r.grid = pts[k].grid;
    if (const std::string why = nonfinite_result(r); !why.empty())
      throw std::runtime_error("its " + plan.sampler_name(pts[k].sampler) + " point at " +
                               std::to_string(pts[k].samples) + " samples: " + why);
  }
}

// Runs one sampler's points in one process: each extending the last, or
// each on its own.
void run_points(PreparedJob& pj, const Plan& plan, Sampler s, const Progress& progress,
                std::vector<Point>& pts) {
  if (plan.base.is_render()) {
    const std::size_t first = pts.size();
    run_render_points(pj, plan, s, progress, pts);
    return check_finite_points(plan, pts, first);
  }
  auto bar_update = [&](std::uint64_t d, std::uint64_t t) {
    if (progress) progress(d, t);
  };
  if (!plan.extends(s)) {
    // Progress in the samples the points run (a grid's: all its points').
    std::uint64_t total = 0, done = 0;
    for (auto n : plan.ns) total += plan.at(s, n).samples;
    for (const std::uint64_t n : plan.ns) {
      auto at = pj.rebind(plan.at(s, n));
      LoopOptions lo;
      lo.progress = [&](std::uint64_t d, std::uint64_t) { bar_update(done + d, total); };
      const LoopOutcome o = run_batches(*at, lo);
      pts.push_back(sweep_point(s, sweep_samples_of(at->job()), at->job().batch, o.result,
                                o.result.seconds));
      check_finite_points(plan, pts, pts.size() - 1);
      done += at->job().samples;
    }
    return;
  }
  std::unique_ptr<Reduction> reduction = pj.start();  // over the full batches run so far
  std::uint64_t done_full = 0;
  double seconds = 0;
  for (const std::uint64_t n : plan.ns) {
    auto at = pj.rebind(plan.at(s, n));
    const std::uint64_t m = at->job().samples;  // n, or whole batches of it
    const std::uint64_t full = m / plan.batch;
    LoopOptions lo;
    lo.first = done_full;
    lo.end = full;  // the remainder batch of this N is not part of the next
    const std::uint64_t base_done = done_full * plan.batch;
    lo.progress = [&](std::uint64_t d, std::uint64_t) {
      bar_update(base_done + d, plan.ns.back());
    };
    LoopOutcome o = run_batches(*at, lo, reduction.get());
    reduction = std::move(o.reduction);
    done_full = full;
    seconds += o.result.seconds;
    if (m % plan.batch) {
      LoopOptions lt;
      lt.first = full;
      const LoopOutcome t = run_batches(*at, lt, reduction.get());
      pts.push_back(sweep_point(s, m, plan.batch, t.result, seconds + t.result.seconds));
    } else {
      pts.push_back(sweep_point(s, m, plan.batch, o.result, seconds));
    }
    check_finite_points(plan, pts, pts.size() - 1);
  }
}

namespace {

// Batches [first, end) of `job` as a shard's part, labelled with what it
// is in the sweep: a point's share, the shared series of an extending
// sampler, or a point's remainder batch.
nlohmann::json part_of(PreparedJob& job, const Shard& shard, std::uint64_t first, std::uint64_t end,
                       Sampler s, const char* role, std::uint64_t n, double* seconds,
                       const Progress& progress) {
  LoopOptions lo;
  lo.progress = progress;
  lo.first = first;
  lo.end = end;
  lo.keep_records = true;
  LoopOutcome o = run_batches(job, lo);
  *seconds += o.result.seconds;
  nlohmann::json p = part_json(job.job(), shard, o.first, o.end, o.records);
  p["sampler"] = to_string(s);
  p["role"] = role;
  p["samples"] = n;
  return p;
}

}  // namespace

bool runs_tail(const Plan& plan, const Shard& sh, std::uint64_t idx) {
  const std::uint64_t full_max = plan.ns.back() / plan.batch;
  return (idx >= sh.first_batch(full_max) && idx < sh.end_batch(full_max)) ||
         (idx >= full_max && sh.index + 1 == sh.count);
}

// A shard's parts of one sampler's sweep: its share of each point's
// batches, or, where points extend one another, its share of the full
// batches of the largest N and the remainder batches that fall in it.
void run_shard(PreparedJob& pj, const Plan& plan, Sampler s, const Shard& sh, nlohmann::json& parts,
               double* seconds, const Progress& progress) {
  if (!plan.extends(s)) {
    for (const std::uint64_t n : plan.ns) {
      auto at = pj.rebind(plan.at(s, n));
      const std::uint64_t b = at->batches();
      parts.push_back(part_of(*at, sh, sh.first_batch(b), sh.end_batch(b), s, "point", n, seconds,
                              progress));
    }
    return;
  }
  const std::uint64_t full_max = plan.ns.back() / plan.batch;
  const std::uint64_t first = sh.first_batch(full_max), end = sh.end_batch(full_max);
  auto series = pj.rebind(plan.at(s, std::max<std::uint64_t>(full_max, 1) * plan.batch));
  parts.push_back(part_of(*series, sh, first, end, s, "series", plan.ns.back(), seconds,
                          progress));
  for (const std::uint64_t n : plan.ns) {
    const std::uint64_t idx = n / plan.batch;
    const Job job = plan.at(s, n);
    if (job.samples % plan.batch == 0 || !runs_tail(plan, sh, idx)) continue;
    auto at = pj.rebind(job);
    parts.push_back(part_of(*at, sh, idx, idx + 1, s, "tail", n, seconds, progress));
  }
}

namespace {

// Replays the records of every shard, in batch order, into each point.
std::vector<Point> replay(const Plan& plan, Sampler s, const std::vector<BatchRecord>& records,
                          const std::map<std::uint64_t, BatchRecord>& tails) {
  std::vector<Point> pts;
  std::unique_ptr<Reduction> reduction = start_reduction(plan.at(s, plan.ns.front()));
  std::uint64_t at = 0;
  for (const std::uint64_t n : plan.ns) {
    const Job job = plan.at(s, n);
    for (const std::uint64_t full = n / plan.batch; at < full; ++at) reduction->add(records[at]);
    std::unique_ptr<Reduction> r = reduction->clone();
    if (job.samples % plan.batch) r->add(tails.at(n));
    pts.push_back(sweep_point(s, job.samples, plan.batch, result_of(job, *r), NAN));
  }
  return pts;
}

}  // namespace

bool is_sweep_partial(const nlohmann::json& j) {
  return j.is_object() && j.value("kind", "") == "sweep" && j.value("partial", false);
}

Plan plan_of_partial(const nlohmann::json& j) {
  Plan plan;
  try {
    plan.base = job_from_resolved(j.at("job"));
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("its job does not read (") + e.what() + ")");
  }
  plan.base.file = j.value("config", "");
  plan.ns = j.at("samples").get<std::vector<std::uint64_t>>();
  plan.batch = j.at("batch").get<std::uint64_t>();
  plan.base.batch_given = j.at("batch_given").get<bool>();
  for (const auto& s : j.at("samplers")) {
    auto sm = sampler_from_string(s.get<std::string>());
    if (!sm) throw std::runtime_error("unknown sampler " + s.dump());
    plan.samplers.push_back(*sm);
  }
  if (plan.hash() != j.at("sweep_hash").get<std::string>())
    throw std::runtime_error("its sweep description does not match its hash");
  if (plan.base.is_render()) throw std::runtime_error("it is a render's, whose sweeps never shard");
  // What the hash cannot vouch for, since it may be recomputed: the points
  // are replayed in order, and the batch divides them.
  if (plan.ns.empty() || plan.samplers.empty())
    throw std::runtime_error("its sweep has no sample counts or no samplers");
  for (std::size_t i = 0; i < plan.ns.size(); ++i)
    if (plan.ns[i] == 0 || (i && plan.ns[i] <= plan.ns[i - 1]))
      throw std::runtime_error("its sample counts are not ascending from 1");
  if (plan.batch == 0) throw std::runtime_error("its batch is 0");
  return plan;
}

std::string sweep_part_problem(const Plan& plan, const Shard& sh, const nlohmann::json& j) {
  std::string sampler, role;
  std::uint64_t n = 0;
  Part p;
  try {
    sampler = j.at("sampler").get<std::string>();
    role = j.at("role").get<std::string>();
    n = j.at("samples").get<std::uint64_t>();
    p = part_from_json(j, "");
  } catch (const std::exception& e) {
    return std::string("a part does not read (") + e.what() + ")";
  }
  const std::string its = "its " + sampler + " " + role + " at N = " + std::to_string(n);
  const std::optional<Sampler> s = sampler_from_string(sampler);
  bool planned = s && std::find(plan.samplers.begin(), plan.samplers.end(), *s) !=
                          plan.samplers.end() &&
                 std::find(plan.ns.begin(), plan.ns.end(), n) != plan.ns.end();
  if (planned) {
    if (!plan.extends(*s))
      planned = role == "point";
    else if (role == "series")
      planned = n == plan.ns.back();
    else
      planned = role == "tail" && plan.at(*s, n).samples % plan.batch != 0;
  }
  if (!planned) return its + " is no part of the sweep";
  if (p.index != sh.index || p.count != sh.count)
    return its + " is of shard " + Shard{p.index, p.count}.str() + ", not of the file's " +
           sh.str();
  // As run_shard cuts them: the series runs the full batches of the
  // largest N (a job of at least one batch), a tail the last batch of its
  // point, a point its shard's share of its own batches.
  const std::uint64_t full_max = plan.ns.back() / plan.batch;
  const Job job =
      plan.at(*s, role == "series" ? std::max<std::uint64_t>(full_max, 1) * plan.batch : n);
  if (p.hash != job.hash() || p.job != job.resolved())
    return its + " holds a job other than the sweep's";
  std::optional<BatchRange> covers;
  if (role == "tail") {
    const std::uint64_t idx = n / plan.batch;
    if (!runs_tail(plan, sh, idx)) return its + " is not shard " + sh.str() + "'s to run";
    covers = BatchRange{idx, idx + 1};
  } else if (role == "series") {
    covers = BatchRange{sh.first_batch(full_max), sh.end_batch(full_max)};
  }
  if (auto why = part_problem(job, p, covers); !why.empty()) return "in " + its + ", " + why;
  return "";
}

std::vector<Point> merge_sweep_parts(
    const std::vector<std::pair<std::string, nlohmann::json>>& parts, Plan& plan) {
  const auto& j0 = parts.front().second;
  const std::string hash = j0.at("sweep_hash").get<std::string>();
  plan = plan_of_partial(j0);
  // Every part of every shard, by what it is: (sampler, role, samples).
  std::map<std::tuple<std::string, std::string, std::uint64_t>, std::vector<Part>> by_role;
  for (const auto& [f, j] : parts) {
    if (j.at("sweep_hash").get<std::string>() != hash)
      throw std::runtime_error(f + " is a shard of a different sweep than " + parts.front().first);
    for (const auto& p : j.at("parts"))
      by_role[{p.at("sampler").get<std::string>(), p.at("role").get<std::string>(),
               p.at("samples").get<std::uint64_t>()}]
          .push_back(part_from_json(p, f));
  }
  auto parts_of = [&](Sampler s, const char* role, std::uint64_t n) {
    auto it = by_role.find({to_string(s), role, n});
    if (it == by_role.end())
      throw std::runtime_error("no shard holds the " + std::string(role) + " of " + to_string(s) +
                               " at N = " + std::to_string(n));
    return it->second;
  };
  std::vector<Point> pts;
  const std::uint64_t full_max = plan.ns.back() / plan.batch;
  for (auto s : plan.samplers) {
    if (!plan.extends(s)) {
      for (const std::uint64_t n : plan.ns) {
        const Job job = plan.at(s, n);
        std::unique_ptr<Reduction> r = start_reduction(job);
        for (const auto& rec : join_parts(parts_of(s, "point", n), 0, job.batches(), true))
          r->add(rec);
        pts.push_back(sweep_point(s, sweep_samples_of(job), job.batch, result_of(job, *r), NAN));
      }
      continue;
    }
    const std::vector<BatchRecord> records =
        join_parts(parts_of(s, "series", plan.ns.back()), 0, full_max, true);
    std::map<std::uint64_t, BatchRecord> tails;
    for (auto n : plan.ns)
      if (plan.at(s, n).samples % plan.batch) {
        const std::uint64_t idx = n / plan.batch;
        tails[n] = join_parts(parts_of(s, "tail", n), idx, idx + 1, false).at(0);
      }
    auto p = replay(plan, s, records, tails);
    pts.insert(pts.end(), p.begin(), p.end());
  }
  return pts;
}

}  // namespace strata
