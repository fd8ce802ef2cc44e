#pragma once
// The result file of a job: <out>/<name>.json, written atomically.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "strata/device.hpp"
#include "strata/integrator.hpp"

namespace strata {

nlohmann::json result_json(const PreparedJob& job, const IntegrateOutcome& outcome,
                           const DeviceInfo& device);

// Writes <out>/<name>.json via a temporary file and a rename; returns the path.
std::filesystem::path write_result(const std::filesystem::path& out_dir, const std::string& name,
                                   const nlohmann::json& result);

}  // namespace strata
