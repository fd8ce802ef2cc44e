#pragma once
// A job's result file: <out>/<name>.json, written atomically.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "strata/result.hpp"

namespace strata {

// JSON has no NaN or Inf: such values become null.
nlohmann::json num(double v);
// A vector-valued integral's fields into r: components, then estimate,
// stderr, variance and ci95 as arrays of one per component, ci95_factor,
// and with covariance the K x K matrix as rows.
void component_fields(const ComponentEstimates& c, nlohmann::json& r);

// The fields of <name>.json for a result.
nlohmann::json result_json(const Result& result);

// Writes <out>/<name>.json via a temporary file and a rename; returns the
// path. A partial result ("partial": true) gets a "checksum" of the rest of
// its content (core/hash.hpp: seal_json), which `strata merge` checks.
std::filesystem::path write_result(const std::filesystem::path& out_dir, const std::string& name,
                                   const nlohmann::json& result);

}  // namespace strata
