#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <ostream>

#include "cl/device.hpp"
#include "cli/commands.hpp"
#include "cli/preamble.hpp"
#include "cli/progress.hpp"
#include "core/atomic_file.hpp"
#include "core/hash.hpp"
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
    if (sl.expected) {
      std::snprintf(buf, sizeof buf, "%+g", *sl.expected);
      out << " (expected " << buf << ")";
    }
    out << "\n";
  }
  out << job.name << ": sweep -> " << base.string() << ".{csv,json,svg}\n";
}

}  // namespace

int sweep_command(const SweepRequest& req, std::ostream& out, std::ostream& err) {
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
  ProgramCache cache = program_cache_for(req.run);
  std::optional<Device> device = open_request_device(req.run, out, err);
  if (!device) return kExitUsage;
  // Every kernel is built before anything runs.
  std::vector<std::vector<std::unique_ptr<PreparedJob>>> built(plans.size());
  bad = 0;
  for (std::size_t i = 0; i < plans.size(); ++i)
    for (auto s : plans[i].samplers) {
      const Job j = plans[i].at(s, plans[i].ns.back());
      auto pj = build_job(*device, cache, j, req.run, false, err,
                          "its " + plans[i].sampler_name(s) + " sweep: ");
      if (!pj) {
        ++bad;
        continue;
      }
      // The kind says what it cannot run: a shard, or a point too small or
      // too large for it.
      std::string why = refusal(*pj, req.run.shard);
      for (std::size_t k = 0; k < plans[i].ns.size() && why.empty(); ++k)
        why = pj->refusal(plans[i].at(s, plans[i].ns[k]));
      if (!why.empty()) {
        err << "error: " << j.file << ":" << j.line << ": job '" << j.name << "': its "
            << plans[i].sampler_name(s) << " sweep: " << why << "\n";
        ++bad;
        continue;
      }
      pj->warm_up();
      built[i].push_back(std::move(pj));
    }
  if (bad && !keep_going) {
    err << bad << " kernel" << (bad == 1 ? "" : "s")
        << " could not be built or run as asked; nothing was run\n";
    return kExitUsage;
  }
  // With --keep-going, a job with a kernel that did not build is left out.
  for (std::size_t i = plans.size(); i-- > 0;)
    if (built[i].size() != plans[i].samplers.size()) {
      plans.erase(plans.begin() + static_cast<std::ptrdiff_t>(i));
      built.erase(built.begin() + static_cast<std::ptrdiff_t>(i));
      ++left_out;
    }
  if (!ensure_out_dir(req.run.out_dir, err)) return kExitUsage;
  // A shard's partial must not replace another shard's partial or a whole
  // sweep (whose CSV and SVG would then disagree with it).
  if (req.run.shard)
    for (const auto& plan : plans) {
      const fs::path path = req.run.out_dir / (plan.base.name + ".sweep.json");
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

  int status = left_out ? kExitJobFailed : kExitOk;
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const Plan& plan = plans[i];
    try {
      if (!req.run.shard) {
        std::vector<Point> pts;
        for (std::size_t k = 0; k < plan.samplers.size(); ++k) {
          ProgressBar bar(plan.base.name + " [" + plan.sampler_name(plan.samplers[k]) + "]",
                          req.run.progress && !req.run.quiet);
          run_points(
              *built[i][k], plan, plan.samplers[k],
              [&](std::uint64_t d, std::uint64_t t) { bar.update(d, t); }, pts);
        }
        const WrittenSweep w = write_sweep(req.run.out_dir, plan, pts, device->info().name);
        if (!req.run.quiet) print_sweep(out, plan, w, req.run.out_dir);
        continue;
      }
      nlohmann::json parts = nlohmann::json::array();
      double seconds = 0;
      for (std::size_t k = 0; k < plan.samplers.size(); ++k)
        run_shard(*built[i][k], plan, plan.samplers[k], *req.run.shard, parts, &seconds);
      nlohmann::json j = plan.describe();
      j["kind"] = "sweep";
      j["partial"] = true;
      j["name"] = plan.base.name;
      j["config"] = plan.base.file;
      j["sweep_hash"] = plan.hash();
      j["shard"] = {{"index", req.run.shard->index}, {"count", req.run.shard->count}};
      j["parts"] = parts;
      j["seconds"] = seconds;
      j["device"] = device->info().name;
      j["strata_version"] = kVersion;
      seal_json(j);  // strata merge refuses a partial sweep whose content has changed
      const fs::path path = req.run.out_dir / (plan.base.name + ".sweep.json");
      write_file_atomic(path, j.dump(1) + "\n");
      if (!req.run.quiet)
        out << plan.base.name << ": shard " << req.run.shard->str() << " of its sweep -> "
            << path.string() << " (join the shards with strata merge)\n";
    } catch (const std::exception& e) {
      err << "error: sweep of job '" << plan.base.name << "' failed: " << e.what() << "\n";
      status = kExitJobFailed;
    }
  }
  return status;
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
