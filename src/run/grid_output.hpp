#pragma once
// A grid job's estimates per point (Grid, GridEstimates), as the files
// beside its result: <name>.grid.csv (a header, then a row per point: its
// parameters under their names, estimate, stderr (with components
// estimate[k], stderr[k] for each in turn), samples, converged) and
// <name>.grid.json (the same, with each point's variance and interval).
// Both written atomically, before the result file that names them.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "strata/result.hpp"

namespace strata {

std::string grid_csv_name(const Job& job);
std::string grid_json_name(const Job& job);
// The CSV text, and the JSON document.
std::string grid_csv(const Job& job, const GridEstimates& g);
nlohmann::json grid_json(const Job& job, const GridEstimates& g);
void write_grid_outputs(const std::filesystem::path& out_dir, const Job& job,
                        const GridEstimates& g);

}  // namespace strata
