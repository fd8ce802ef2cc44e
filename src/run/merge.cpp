#include "run/merge.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>

#include "core/exact_json.hpp"
#include "core/reducer.hpp"
#include "run/kinds.hpp"
#include "run/request.hpp"
#include "run/result_json.hpp"
#include "run/sweep.hpp"
#include "strata/job.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

struct Part {
  std::string file;
  nlohmann::json result;
  std::uint64_t index = 0, count = 0, first = 0, end = 0;
};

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
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(p, ec))
        if (e.path().extension() == ".json") found.push_back(e.path().string());
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else {
      files.push_back(p);
    }
  }
  return files;
}

std::string list(const std::vector<std::uint64_t>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s;
}

// Merges one job's partials; throws std::runtime_error naming the problem.
nlohmann::json merge_job(std::vector<Part>& parts) {
  const Part& p0 = parts.front();
  const std::string hash = p0.result.at("config_hash").get<std::string>();
  for (const auto& p : parts) {
    if (p.result.at("config_hash").get<std::string>() != hash)
      throw std::runtime_error(p.file + " has config hash " +
                               p.result["config_hash"].get<std::string>() + " but " + p0.file +
                               " has " + hash + ": they are shards of different configs");
    if (p.count != p0.count)
      throw std::runtime_error(p.file + " is one of " + std::to_string(p.count) + " shards but " +
                               p0.file + " is one of " + std::to_string(p0.count));
  }
  Job job = job_from_resolved(p0.result.at("job"));
  if (job.hash() != hash)
    throw std::runtime_error(p0.file + ": its job description does not match its config hash");
  std::sort(parts.begin(), parts.end(),
            [](const Part& a, const Part& b) { return a.index < b.index; });
  std::vector<std::uint64_t> seen(p0.count, 0);
  for (const auto& p : parts) ++seen[p.index];
  std::vector<std::uint64_t> missing, twice;
  for (std::uint64_t i = 0; i < p0.count; ++i) {
    if (seen[i] == 0) missing.push_back(i);
    if (seen[i] > 1) twice.push_back(i);
  }
  if (!twice.empty())
    throw std::runtime_error("shard" + std::string(twice.size() > 1 ? "s " : " ") + list(twice) +
                             " of " + std::to_string(p0.count) +
                             " given more than once (overlapping parts)");
  if (!missing.empty())
    throw std::runtime_error("missing shard" + std::string(missing.size() > 1 ? "s " : " ") +
                             list(missing) + " of " + std::to_string(p0.count) +
                             "; run them with --shard I/" + std::to_string(p0.count));
  // The ranges must tile [0, batches): the assignment is fixed, so anything
  // else means a part was edited or came from another strata.
  const std::uint64_t batches = job.batches();
  std::uint64_t at = 0;
  std::unique_ptr<Reduction> reduction = start_reduction(job);
  double seconds = 0, build_seconds = 0;
  std::uint64_t resumes = 0;
  std::vector<std::string> devices;
  for (const auto& p : parts) {
    if (p.first != at)
      throw std::runtime_error(p.file + " covers batches from " + std::to_string(p.first) +
                               " but the shards before it end at " + std::to_string(at) +
                               (p.first > at ? " (a gap)" : " (an overlap)"));
    const auto records = records_from_json(p.result.at("records"));
    if (records.size() != p.end - p.first)
      throw std::runtime_error(p.file + " holds " + std::to_string(records.size()) +
                               " batch records for batches [" + std::to_string(p.first) + ", " +
                               std::to_string(p.end) + ")");
    for (const auto& r : records) reduction->add(r);
    at = p.end;
    seconds += p.result.value("seconds", 0.0);
    build_seconds += p.result.value("kernel_build_seconds", 0.0);
    resumes += p.result.value("resumes", std::uint64_t{0});
    const std::string dev = p.result.value("device", "");
    if (std::find(devices.begin(), devices.end(), dev) == devices.end()) devices.push_back(dev);
  }
  if (at != batches)
    throw std::runtime_error("the shards cover batches [0, " + std::to_string(at) + ") of " +
                             std::to_string(batches));
  job.file = p0.result.value("config", "");
  Result res = result_of(job, *reduction);
  res.seconds = seconds;
  res.build_seconds = build_seconds;
  res.lanes = p0.result.value("kernel_lanes", 1);
  res.cache = "merged";
  for (std::size_t i = 0; i < devices.size(); ++i) res.device += (i ? ", " : "") + devices[i];
  res.resumes = resumes;
  nlohmann::json r = result_json(res);
  r["merged_shards"] = p0.count;
  return r;
}

}  // namespace

int merge_command(const MergeRequest& req, std::ostream& out, std::ostream& err) {
  bool any_dir = false;
  const auto files = expand(req.parts, &any_dir);
  std::map<std::string, std::vector<Part>> jobs;
  std::vector<std::string> sweeps;
  int bad = 0;
  for (const auto& f : files) {
    try {
      nlohmann::json r = read_json(f);
      if (is_sweep_partial(r)) {
        sweeps.push_back(f);
        continue;
      }
      if (!r.is_object() || !r.value("partial", false)) {
        if (any_dir) continue;  // a directory may hold finished results too
        throw std::runtime_error("it is not a partial result (run shards with --shard I/N)");
      }
      Part p;
      p.file = f;
      p.index = r.at("shard").at("index").get<std::uint64_t>();
      p.count = r.at("shard").at("count").get<std::uint64_t>();
      p.first = r.at("shard").at("first_batch").get<std::uint64_t>();
      p.end = r.at("shard").at("end_batch").get<std::uint64_t>();
      if (p.count == 0 || p.index >= p.count || p.end < p.first)
        throw std::runtime_error("its shard fields are out of range");
      p.result = std::move(r);
      jobs[p.result.at("name").get<std::string>()].push_back(std::move(p));
    } catch (const std::exception& e) {
      err << "error: " << f << ": " << e.what() << "\n";
      ++bad;
    }
  }
  if (bad) {
    err << bad << " part" << (bad == 1 ? "" : "s") << " could not be read; nothing was merged\n";
    return kExitUsage;
  }
  if (jobs.empty() && sweeps.empty()) {
    err << "error: no partial results among the parts given; nothing was merged\n";
    return kExitUsage;
  }
  int status = kExitOk;
  for (auto& [name, parts] : jobs) {
    try {
      const nlohmann::json r = merge_job(parts);
      const auto path = write_result(req.out_dir, name, r);
      if (!req.quiet) {
        auto value = [&](const char* k) { return r[k].is_number() ? r[k].get<double>() : NAN; };
        char buf[96];
        std::snprintf(buf, sizeof buf, "%.10g ± %.3g", value("estimate"), value("stderr"));
        out << name << ": " << buf << " from " << parts.size() << " shards -> " << path.string()
            << "\n";
      }
    } catch (const std::exception& e) {
      err << "error: job '" << name << "': " << e.what() << "; nothing was written for it\n";
      status = kExitUsage;
    }
  }
  if (!sweeps.empty()) {
    const int s = merge_sweeps(sweeps, req.out_dir, req.quiet, out, err);
    if (s != kExitOk) status = s;
  }
  return status;
}

}  // namespace strata
