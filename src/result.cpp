#include "strata/result.hpp"

#include <cmath>

#include "strata/atomic_file.hpp"
#include "strata/version.hpp"

namespace strata {
namespace {
// JSON has no NaN or Inf: such values become null.
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
}  // namespace

RunInfo run_info(const PreparedJob& pj, const DeviceInfo& device) {
  RunInfo i;
  i.build_seconds = pj.build_seconds;
  i.lanes = pj.width;
  i.cache = pj.cache;
  i.device = device.name;
  return i;
}

nlohmann::json result_json(const Job& job, const Estimate& e, const RunInfo& info) {
  nlohmann::json r = {
      {"name", job.name},
      {"type", job.type},
      {"sampler", to_string(job.sampler)},
      {"precision", to_string(job.precision)},
      {"dims", job.dims},
      {"samples", job.samples},
      {"batch", job.batch},
      {"batches", e.batches},
      {"estimate", num(e.estimate)},
      {"stderr", num(e.stderr_)},
      {"variance", num(e.variance)},
      {"ci95", {num(e.ci95_lo), num(e.ci95_hi)}},
      {"ci95_factor", num(e.ci95_factor)},
      {"used", e.used},
      {"nonfinite", e.nonfinite},
      {"seconds", info.seconds},
      {"samples_per_second", info.seconds > 0
                                 ? num(static_cast<double>(e.used + e.nonfinite) / info.seconds)
                                 : nlohmann::json()},
      {"kernel_build_seconds", info.build_seconds},
      {"kernel_lanes", info.lanes},
      {"kernel_cache", info.cache},
      {"device", info.device},
      {"resumes", info.resumes},
      {"seed", job.seed},
      {"strata_version", kVersion},
      {"config", job.file},
      {"config_hash", job.hash()},
  };
  if (job.exact) {
    r["exact"] = *job.exact;
    r["error"] = num(e.estimate - *job.exact);
  }
  nlohmann::json warnings = nlohmann::json::array();
  if (e.nonfinite > 0)
    warnings.push_back(std::to_string(e.nonfinite) +
                       " samples were NaN or Inf and were left out of the estimate; if the "
                       "integrand is singular there, the estimate is biased");
  r["warnings"] = warnings;
  return r;
}

std::filesystem::path write_result(const std::filesystem::path& out_dir, const std::string& name,
                                   const nlohmann::json& result) {
  const auto path = out_dir / (name + ".json");
  write_file_atomic(path, result.dump(2) + "\n");
  return path;
}

}  // namespace strata
