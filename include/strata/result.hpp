#pragma once
// The result file of a job: <out>/<name>.json, written atomically.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cl/device.hpp"
#include "integrate/integrator.hpp"

namespace strata {

// How a job's estimate came about, beside the numbers themselves.
struct RunInfo {
  double seconds = 0;  // sampling time, over all resumed runs or merged shards
  double build_seconds = 0;
  int lanes = 1;
  std::string cache = "compiled";  // where the kernel came from
  std::string device;
  std::uint64_t resumes = 0;  // times the run went on from a checkpoint
  // A job with a target error: whether it met it before its ceiling.
  bool converged = false;
};

// Relative error below which a single-precision estimate is limited by
// rounding rather than by sampling (2^-20).
constexpr double kSingleResolution = 1.0 / (1 << 20);

RunInfo run_info(const PreparedJob& job, const DeviceInfo& device);

nlohmann::json result_json(const Job& job, const Estimate& estimate, const RunInfo& info);

struct VegasOutcome;
// What a vegas result adds: chi2_dof, chi2_p, reliable, and each iteration.
void add_vegas_fields(nlohmann::json& result, const Job& job, const VegasOutcome& outcome);

// Writes <out>/<name>.json via a temporary file and a rename; returns the path.
std::filesystem::path write_result(const std::filesystem::path& out_dir, const std::string& name,
                                   const nlohmann::json& result);

}  // namespace strata
