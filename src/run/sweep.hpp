#pragma once
// Sweeps: a job run at a list of sample counts, to see how its error falls
// with N. All points of one sampler share one batch size and one random
// stream where they can, so each point extends the one before it (the sweep
// costs about its largest N), and every point has exactly the bits that
// `strata run --samples N` with that batch gives. The pieces here run
// points through the batch loop, cut a shard's parts (run/parts.hpp), join
// them again and write <out>/<name>.sweep.{csv,json,svg}; `strata sweep`
// (src/cli) puts them together and prints. A render's points are its
// images at each spp, and what they say of their noise (run/render_sweep.hpp).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/fit.hpp"
#include "core/plot.hpp"
#include "core/kind.hpp"
#include "core/shard.hpp"
#include "render/image_figures.hpp"
#include "run/image_output.hpp"
#include "strata/config.hpp"
#include "strata/job.hpp"
#include "strata/result.hpp"

namespace strata {

// One job's sweep: the counts, the samplers, and how each sampler's points
// relate. Plain Monte Carlo does not care how samples are grouped, so its
// points share one batch size and each extends the last. A replicated
// sampler's point (stratified, latin, sobol) is only as good as its batches,
// which get finer as they grow, so each of its points is the run
// `strata run --samples N` would do (batch N/16, up to 2^20), unless the
// config fixes the batch, in which case those extend too. A render's
// independent and sobol samples do not depend on its spp, so their points
// extend one another whatever the passes; its stratified points, whose
// strata are cut from spp, are each their own run. A grid's counts are
// each grid point's, and its points too are each their own run, since a
// grid lays its batches out point after point.
struct Plan {
  Job base;
  std::vector<std::uint64_t> ns;
  std::vector<Sampler> samplers;
  std::uint64_t batch = 1;  // of the extending samplers (a render: its spp_per_pass)
  // A render's reference image, read and checked by plan_for; null for none.
  std::shared_ptr<const RgbImage> reference;

  // A sampler's name in this job's words (a render's plain is "independent").
  std::string sampler_name(Sampler s) const;

  bool extends(Sampler s) const {
    if (base.is_render()) return s != Sampler::Stratified;
    return base.integral().grid.empty() && batches_extend(s, base.batch_given);
  }
  // The batch `strata run --samples n` runs with (a render's passes do not
  // change its bits, so its points take run's spp_per_pass).
  std::uint64_t batch_for(Sampler s, std::uint64_t n) const {
    if (base.is_render())
      return base.batch_given ? base.batch : default_spp_per_pass(n, base.render().pixels());
    // A grid's points are each their own run, with the config's batch if
    // it gives one.
    if (!base.integral().grid.empty()) return base.batch_given ? batch : default_batch(n, s);
    return extends(s) ? batch : default_batch(n, s);
  }
  Job at(Sampler s, std::uint64_t n) const {
    Job j = base;
    j.sampler = s;
    j.resize(n, batch_for(s, n));  // a vegas point is its own run, iterations and all
    return j;
  }
  nlohmann::json describe() const {
    nlohmann::json names = nlohmann::json::array();
    for (auto s : samplers) names.push_back(to_string(s));
    return {{"job", base.resolved()},
            {"samples", ns},
            {"samplers", names},
            {"batch", batch},
            {"batch_given", base.batch_given}};
  }
  // Shards of one sweep must agree on all of it.
  std::string hash() const;
};

struct Point {
  Sampler sampler;
  std::uint64_t samples = 0;  // run: N, or N rounded down to whole batches (a grid's: each point's)
  std::uint64_t batch = 0;
  Estimate e;
  double seconds = NAN;               // sampling time to reach this N; unknown after a merge
  std::optional<ImageFigures> image;  // a render's
  // A vector-valued job's components, a grid's points (Result's).
  std::shared_ptr<const ComponentEstimates> components;
  std::shared_ptr<const GridEstimates> grid;
};

// The point of sampler s at `samples` (a grid's: each point's) whose run
// gave r.
Point sweep_point(Sampler s, std::uint64_t samples, std::uint64_t batch, const Result& r,
                  double seconds);

// A slope a written sweep fitted, for printing: of one sampler's `figure`
// ("stderr"; a render's "relative variance", "RMSE") against N.
struct SweepSlope {
  std::string sampler, figure;
  SlopeFit fit;
  std::optional<double> expected;  // where the theory fixes it
  // Of a job of many values (components, grid points): `fit` is of their
  // median, and each value's own slope lies in [low, high].
  std::size_t values = 1;
  std::string value_name;  // "components", "grid points"
  double low = NAN, high = NAN;
};
struct WrittenSweep {
  nlohmann::json json;  // <name>.sweep.json's
  std::vector<SweepSlope> slopes;
};

// Why a job cannot be swept over `samples` with `samplers` (empty: its
// [job.sweep] table's, else its own sampler), `shard` of it when given, or
// its plan. (Whether its samplers shard is their kinds' to say, once built;
// a render's sweep does not shard yet.)
std::optional<Plan> plan_for(const Job& job, const std::vector<std::uint64_t>& samples,
                             const std::vector<Sampler>& samplers, std::string* why,
                             const std::optional<Shard>& shard = std::nullopt);

using Progress = std::function<void(std::uint64_t done, std::uint64_t total)>;

// Throws std::runtime_error, with the cause, when a point from pts[first]
// on has an estimate or error that is not a finite number: a sweep fails
// rather than write one, as a run of the job does (nonfinite_result).
void check_finite_points(const Plan& plan, const std::vector<Point>& pts, std::size_t first = 0);

// Runs one sampler's points in one process (pj built for the plan's largest
// point): each extending the last, or each on its own; throws as
// check_finite_points does.
void run_points(PreparedJob& pj, const Plan& plan, Sampler s, const Progress& progress,
                std::vector<Point>& pts);

// A shard's parts of one sampler's sweep, appended to `parts`; adds their
// sampling time to *seconds. `progress` is called after each launch with
// the work done in the part it is running.
void run_shard(PreparedJob& pj, const Plan& plan, Sampler s, const Shard& shard,
               nlohmann::json& parts, double* seconds, const Progress& progress = {});

// The plan a partial sweep describes, once it reads and matches its
// sweep_hash, with sample counts ascending from 1 and a batch of at least
// 1; throws std::runtime_error saying what is wrong.
Plan plan_of_partial(const nlohmann::json& j);

// Whether shard `sh` of an extending sampler's sweep runs the remainder
// batch `idx` of a point: the shard whose share of the series' full batches
// holds it, or the last shard for one past them all.
bool runs_tail(const Plan& plan, const Shard& sh, std::uint64_t idx);

// Why `part`, from the partial sweep of shard `sh` of `plan`, is not what
// run_shard wrote, or "": a sampler, role and N the plan has, the file's
// shard, the job the plan runs there (config hash and all), and the batches
// and records that shard of it holds (run/integrity.hpp's part_problem).
std::string sweep_part_problem(const Plan& plan, const Shard& sh, const nlohmann::json& part);

// The plan and points of one sweep from the partial sweeps of its shards
// (file, content), each already checked (run/merge.hpp's read_partials);
// throws std::runtime_error naming what is missing, repeated or foreign.
std::vector<Point> merge_sweep_parts(
    const std::vector<std::pair<std::string, nlohmann::json>>& parts, Plan& plan);

// Writes the CSV, JSON and SVG of a finished sweep; returns the JSON and
// its slopes.
WrittenSweep write_sweep(const std::filesystem::path& out_dir, const Plan& plan,
                         const std::vector<Point>& pts, const std::string& device);

bool is_sweep_partial(const nlohmann::json& j);

// Shared by the sweep writers: a fit as the JSON has it, and a number as
// the CSV has it ("" when not finite).
nlohmann::json fit_json(const SlopeFit& f);
std::string csv_number(double v);

// The fields an integral's sweep JSON opens with: the job, the plan, the
// points, the fits, the device and the version.
nlohmann::json integral_sweep_json(const Plan& plan, nlohmann::json rows, nlohmann::json fits,
                                   const std::string& device);

// Writes <out_dir>/<name>.sweep.{csv,svg,json}, each atomically; the JSON
// is moved into the returned sweep.
WrittenSweep write_sweep_files(const std::filesystem::path& out_dir, const std::string& name,
                               const std::string& csv, const LogLogPlot& plot, nlohmann::json j,
                               std::vector<SweepSlope> slopes);

}  // namespace strata
