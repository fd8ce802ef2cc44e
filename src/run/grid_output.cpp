#include "run/grid_output.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/atomic_file.hpp"
#include "run/result_json.hpp"

namespace strata {
namespace {

// Round-trip digits; nan where the estimate is none.
std::string number(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string grid_csv_name(const Job& job) { return job.name + ".grid.csv"; }
std::string grid_json_name(const Job& job) { return job.name + ".grid.json"; }

std::string grid_csv(const Job& job, const GridEstimates& g) {
  const Grid& grid = job.integral().grid;
  const int k = job.integral().components;
  std::ostringstream out;
  for (const auto& n : grid.names) out << n << ",";
  // With components, each one's estimate and error side by side.
  if (k == 1)
    out << "estimate,stderr,";
  else
    for (int c = 0; c < k; ++c) out << "estimate[" << c << "],stderr[" << c << "],";
  out << "samples,converged\n";
  for (std::size_t p = 0; p < g.points.size(); ++p) {
    const Estimate& e = g.points[p];
    for (double v : grid.points[p]) out << number(v) << ",";
    if (k == 1)
      out << number(e.estimate) << "," << number(e.standard_error) << ",";
    else
      for (const Estimate& c : g.components[p].components)
        out << number(c.estimate) << "," << number(c.standard_error) << ",";
    // converged: whether the point met its target (empty without one).
    out << e.used + e.nonfinite << ","
        << (g.converged.empty() ? "" : g.converged[p] ? "true" : "false") << "\n";
  }
  return out.str();
}

nlohmann::json grid_json(const Job& job, const GridEstimates& g) {
  const Grid& grid = job.integral().grid;
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t p = 0; p < g.points.size(); ++p) {
    const Estimate& e = g.points[p];
    nlohmann::json params = nlohmann::json::object();
    for (std::size_t i = 0; i < grid.names.size(); ++i) params[grid.names[i]] = grid.points[p][i];
    nlohmann::json point = {{"params", params},
                            {"estimate", num(e.estimate)},
                            {"stderr", num(e.standard_error)},
                            {"variance", num(e.variance)},
                            {"ci95", {num(e.ci95_lo), num(e.ci95_hi)}},
                            {"samples", e.used + e.nonfinite},
                            {"nonfinite", e.nonfinite}};
    if (!g.components.empty()) component_fields(g.components[p], point);
    if (!g.converged.empty()) point["converged"] = static_cast<bool>(g.converged[p]);
    points.push_back(point);
  }
  nlohmann::json j = {{"name", job.name},
                      {"parameters", grid.names},
                      {"samples_per_point", grid.point_samples},
                      {"common_random_numbers", grid.common_random_numbers},
                      {"points", points}};
  if (job.integral().components > 1) j["components"] = job.integral().components;
  if (grid.common_random_numbers)
    j["note"] =
        "every point drew the same sample points: the points' errors are correlated, and the "
        "difference of two neighbouring points has a far smaller error than either stderr";
  return j;
}

void write_grid_outputs(const std::filesystem::path& out_dir, const Job& job,
                        const GridEstimates& g) {
  write_file_atomic(out_dir / grid_csv_name(job), grid_csv(job, g));
  write_file_atomic(out_dir / grid_json_name(job), grid_json(job, g).dump(2) + "\n");
}

}  // namespace strata
