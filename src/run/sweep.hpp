#pragma once
// `strata sweep`: a job run at a list of sample counts, to see how its error
// falls with N. All points of one sampler share one batch size and one
// random stream, so each point extends the one before it (the sweep costs
// about its largest N), and every point has exactly the bits that
// `strata run --samples N` with that batch gives.
//
// Writes <out>/<name>.sweep.csv (one row per sampler and N),
// <out>/<name>.sweep.json (the rows, and per sampler the fitted log-log slope
// of stderr against N with its uncertainty) and <out>/<name>.sweep.svg.
// With --shard I/N a process runs shard I's share of every point's batches
// (of the shared stream's batches, for points that extend one another), as
// `strata run --shard` assigns them, and writes a partial sweep JSON with
// their records, which `strata merge` joins.
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "run/request.hpp"
#include "strata/job.hpp"

namespace strata {

struct SweepRequest {
  RunRequest run;                      // configs, device, out, seed, shard, ...
  std::vector<std::uint64_t> samples;  // empty: each job's [job.sweep] samples
  std::vector<Sampler> samplers;       // empty: [job.sweep] samplers, else the job's
};

int sweep_command(const SweepRequest& req, std::ostream& out, std::ostream& err);

// Least-squares line through (log10 x, log10 y): the convergence slope and
// its standard error (NaN with fewer than 3 points). Points with x or y not
// positive and finite are left out.
struct SlopeFit {
  double slope = 0, slope_stderr = 0, intercept = 0;
  std::size_t points = 0;
};
SlopeFit fit_loglog(const std::vector<double>& x, const std::vector<double>& y);

bool is_sweep_partial(const nlohmann::json& j);
// Joins partial sweeps (files) into full sweep outputs; exit status as merge.
int merge_sweeps(const std::vector<std::pair<std::string, nlohmann::json>>& files,
                 const std::filesystem::path& out_dir, bool quiet, std::ostream& out,
                 std::ostream& err);

}  // namespace strata
