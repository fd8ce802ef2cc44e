#include "run/merge.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/exact_json.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"
#include "core/reducer.hpp"
#include "run/integrity.hpp"
#include "run/kinds.hpp"
#include "run/result_json.hpp"
#include "run/sweep.hpp"
#include "strata/config.hpp"
#include "strata/job.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

nlohmann::json read_json(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read it");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("it is not JSON (") + e.what() + ")");
  }
}

// Files named on the command line, and the *.json files in named directories
// (those that are partial results; other results in a directory are ignored).
std::vector<std::string> expand(const std::vector<std::string>& parts, bool* any_dir) {
  std::vector<std::string> files;
  for (const auto& p : parts) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      *any_dir = true;
      const std::vector<std::string> found = files_in(p, ".json");
      files.insert(files.end(), found.begin(), found.end());
    } else {
      files.push_back(p);
    }
  }
  return files;
}

// "shard I/N" as the file says, for the fix in a message (its fields may
// be what is damaged).
std::string which_shard(const nlohmann::json& r) {
  try {
    const auto& s = r.at("shard");
    return "shard " + std::to_string(s.at("index").get<std::uint64_t>()) + "/" +
           std::to_string(s.at("count").get<std::uint64_t>());
  } catch (const nlohmann::json::exception&) {
    return "its shard";
  }
}

// Throws unless the file's checksum matches its content.
void check_seal(const nlohmann::json& r, const std::string& rerun) {
  switch (seal_of(r)) {
    case Seal::Intact:
      return;
    case Seal::Missing:
      throw std::runtime_error("it carries no checksum (written by an older strata, or edited)" +
                               rerun);
    case Seal::Broken:
      throw std::runtime_error("edited or damaged (its checksum does not match its content)" +
                               rerun);
  }
}

// Throws unless the job's name is a valid job name and the file's top-level
// name is that name: the files a merge writes are named after it.
void check_name(const nlohmann::json& r, const std::string& job_name, const std::string& rerun) {
  if (const std::string why = job_name_problem(job_name); !why.empty())
    throw std::runtime_error("its job's name " + why);
  if (!r.contains("name") || r["name"] != job_name)
    throw std::runtime_error("it is named " + (r.contains("name") ? r["name"].dump() : "nothing") +
                             " but holds job '" + job_name + "'" + rerun);
}

// A partial run result's part, once its checksum, its job and what its
// records hold have been checked: it is then what the shard ran, and its
// job's name is safe to name a file in the out dir. Throws
// std::runtime_error saying what is wrong, and the fix.
Part verified_part(const nlohmann::json& r, const std::string& file) {
  const std::string rerun = ": rerun " + which_shard(r);
  check_seal(r, rerun);
  Part p = part_from_json(r, file);
  Job job;
  try {
    job = job_from_resolved(p.job);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("its job does not read (") + e.what() + ")" + rerun);
  }
  if (job.hash() != p.hash)
    throw std::runtime_error("its job description does not match its config hash" + rerun);
  check_name(r, job.name, rerun);
  if (const std::string why = part_problem(job, p); !why.empty())
    throw std::runtime_error(why + rerun);
  return p;
}

// A partial sweep, checked as a run's part is: its checksum, its plan
// against its sweep hash, its name, and each of its parts against the plan
// (run/sweep.hpp's sweep_part_problem). Its job's name is then safe to
// name the sweep's files in the out dir. Throws std::runtime_error saying
// what is wrong, and the fix.
void verify_sweep(const nlohmann::json& r) {
  const std::string rerun = ": rerun " + which_shard(r) + " of its sweep";
  check_seal(r, rerun);
  Plan plan;
  try {
    plan = plan_of_partial(r);
  } catch (const std::exception& e) {
    throw std::runtime_error(e.what() + rerun);
  }
  check_name(r, plan.base.name, rerun);
  const Shard sh{r.at("shard").at("index").get<std::uint64_t>(),
                 r.at("shard").at("count").get<std::uint64_t>()};
  if (sh.count == 0 || sh.index >= sh.count)
    throw std::runtime_error("its shard fields are out of range" + rerun);
  for (const auto& part : r.at("parts"))
    if (const std::string why = sweep_part_problem(plan, sh, part); !why.empty())
      throw std::runtime_error(why + rerun);
}

}  // namespace

Partials read_partials(const std::vector<std::string>& paths) {
  bool any_dir = false;
  Partials out;
  for (const auto& f : expand(paths, &any_dir)) {
    try {
      nlohmann::json r = read_json(f);
      if (is_sweep_partial(r)) {
        verify_sweep(r);
        out.sweeps.emplace_back(f, std::move(r));
        continue;
      }
      if (!r.is_object() || !r.value("partial", false)) {
        if (any_dir) continue;  // a directory may hold finished results too
        throw std::runtime_error("it is not a partial result (run shards with --shard I/N)");
      }
      Part p = verified_part(r, f);
      const std::string name = p.job.at("name").get<std::string>();
      out.runs[name].push_back(std::move(p));
      out.run_results[f] = std::move(r);
    } catch (const std::exception& e) {
      out.errors.emplace_back(f, e.what());
    }
  }
  return out;
}

MergedRun merge_run(const std::vector<Part>& given, const Partials& from) {
  const Part& p0 = given.front();
  Job job = job_from_resolved(p0.job);
  job.requested_samples = p0.requested_samples;
  std::unique_ptr<Reduction> reduction;
  if (!p0.reduction.is_null()) {
    // Shards of the tallies: each holds its share's reduction, whole.
    std::vector<nlohmann::json> saved;
    for (const Part& p : check_parts(given, true)) saved.push_back(p.reduction);
    reduction = join_tally_shards(job, saved);
  } else {
    const std::vector<BatchRecord> records = join_parts(given, 0, job.batches(), true);
    reduction = start_reduction(job);
    for (const auto& r : records) reduction->add(r);
  }
  const std::vector<Part>& parts = given;
  double seconds = 0, build_seconds = 0;
  std::uint64_t resumes = 0;
  std::vector<std::string> devices;
  for (const auto& p : parts) {
    const nlohmann::json& r = from.run_results.at(p.file);
    seconds += r.value("seconds", 0.0);
    build_seconds += r.value("kernel_build_seconds", 0.0);
    resumes += r.value("resumes", std::uint64_t{0});
    const std::string dev = r.value("device", "");
    if (std::find(devices.begin(), devices.end(), dev) == devices.end()) devices.push_back(dev);
  }
  const nlohmann::json& r0 = from.run_results.at(p0.file);
  job.file = r0.value("config", "");
  Result res = result_of(job, *reduction);
  res.seconds = seconds;
  res.build_seconds = build_seconds;
  res.lanes = r0.value("kernel_lanes", 1);
  res.cache = "merged";
  for (std::size_t i = 0; i < devices.size(); ++i) res.device += (i ? ", " : "") + devices[i];
  res.resumes = resumes;
  MergedRun out;
  out.json = result_json(res);
  out.json["merged_shards"] = p0.count;
  out.result = std::move(res);
  return out;
}

}  // namespace strata
