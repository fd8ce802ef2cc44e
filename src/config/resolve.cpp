// What takes several parts of a job at once: the defaults that follow from
// its sampler, samples and importance, and the checks across them.
#include <algorithm>
#include <limits>

#include "config/parts.hpp"

namespace strata::cfg {
namespace {

// The inverse_cdf expressions take t and u as their arguments.
void check_importance_args(const JobInput& in, const Job& job) {
  if (job.integral().importance.method != Importance::Method::InverseCdf) return;
  for (const auto& p : job.integral().params)
    if (p.name == "t" || p.name == "u")
      in.c.error(line_of(*in.t.get("params")), in.key("params") + "." + p.name,
                 "'" + p.name +
                     "' is the argument of the importance expressions (t of pdf, u of "
                     "inverse_cdf); rename the parameter");
}

// What a vegas job cannot be given: a batch of its own, an importance
// method that brings its own density, or a target error.
void check_vegas_job(const JobInput& in, Job& job) {
  if (job.sampler != Sampler::Vegas) return;
  Ctx& c = in.c;
  const toml::node* n = in.t.get("batch");
  if (n && says_vegas(in.t))
    c.error(line_of(*n), in.key("batch"),
            "a vegas job splits its samples evenly over its iterations; drop batch and set "
            "iterations and warmup");
  job.batch_given = false;  // a --sampler vegas override splits samples the same way
  if (job.integral().importance.method == Importance::Method::Rejection ||
      job.integral().importance.method == Importance::Method::Tabulated)
    c.error(line_of(*in.t.get("importance")), in.key("importance"),
            std::string(to_string(job.integral().importance.method)) +
                " importance does not compose with vegas (which adapts its own density); use "
                "another sampler");
  if (job.has_target())
    c.error(job.line, in.key("target_rel_error"),
            "a vegas job runs a fixed number of iterations; a target error is not supported "
            "with it yet (drop the target, or use another sampler)");
  const toml::node* points = in.t.get("points");
  if (points && says_vegas(in.t) && job.integral().vegas.points == VegasPoints::Sobol &&
      !job.vegas_nets_apply())
    c.error(line_of(*points), in.key("points"),
            "Sobol' nets through the map need domain = \"box\" and no importance; drop "
            "points (or set it to \"random\")");
}

// What a grid job cannot be given yet: vegas (whose map would be one
// point's), tabulated importance (its pilot's map would be one point's).
void check_grid_job(const JobInput& in, const Job& job) {
  if (job.integral().grid.empty()) return;
  Ctx& c = in.c;
  const int line = line_of(*in.t.get("grid"));
  const std::string key = in.key("grid");
  if (job.sampler == Sampler::Vegas)
    c.error(line, key,
            "a grid runs with the plain, stratified, latin and sobol samplers; vegas (a map "
            "per point) is not supported yet: set another sampler");
  if (job.integral().importance.method == Importance::Method::Tabulated)
    c.error(line, key,
            "tabulated importance trains one density from a pilot run, which would be one "
            "point's: use another importance method with a grid");
  if (std::find(job.sweep_samplers.begin(), job.sweep_samplers.end(), Sampler::Vegas) !=
      job.sweep_samplers.end())
    c.error(line_of(*in.t.get("sweep")), in.key("sweep.samplers"),
            "vegas does not run a grid yet: sweep the other samplers");
  if (job.integral().exact || !job.integral().exact_components.empty())
    c.error(line, key,
            "exact is the value of one integral, and a grid is many: drop exact (the grid's "
            "files hold each point's estimate to compare)");
}

// What a job of components cannot be given yet: vegas (one map for every
// component, also in a sweep), tabulated importance (its pilot histograms
// one |f|); and a covariance from the plain sampler's
// per-lane co-moments of too many pairs. `out` is the components' array.
void check_component_job(const JobInput& in, const Job& job) {
  const Integral& it = job.integral();
  Ctx& c = in.c;
  if (!it.exact_components.empty() && it.components < 2)
    c.error(line_of(*in.t.get("exact")), in.key("exact"),
            "is an array, but the job has one component: give one number");
  if (it.covariance && it.components < 2 && c.ok)
    c.error(line_of(*in.t.get("covariance")), in.key("covariance"),
            "is the covariance between components, and the job has one (its variance is "
            "reported already): drop covariance or set components");
  if (it.components < 2) return;
  const toml::node* cn = in.t.get("components");
  const int line = cn ? line_of(*cn) : line_of(*in.t.get("integrand"));
  const std::string key = cn ? in.key("components") : in.key("integrand");
  for (const auto& p : it.params)
    if (p.name == "out")
      c.error(line_of(*in.t.get("params")), in.key("params.out"),
              "'out' is the array the components are written to; rename the parameter");
  if (job.sampler == Sampler::Vegas)
    c.error(line, key,
            "components run with the plain, stratified, latin and sobol samplers; vegas (one "
            "map for every component) is not supported with them yet: set another sampler");
  if (it.importance.method == Importance::Method::Tabulated)
    c.error(line, key,
            "tabulated importance trains one density on |f| from a pilot run, and components "
            "have several: use another importance method");
  if (it.exact)
    c.error(line_of(*in.t.get("exact")), in.key("exact"),
            "is the value of one integral, and the job has " + std::to_string(it.components) +
                " components: give an array of " + std::to_string(it.components) +
                " values, one per component");
  else if (!it.exact_components.empty() &&
           it.exact_components.size() != static_cast<std::size_t>(it.components))
    c.error(line_of(*in.t.get("exact")), in.key("exact"),
            "has " + std::to_string(it.exact_components.size()) + " values for " +
                std::to_string(it.components) + " components: give one per component");
  if (std::find(job.sweep_samplers.begin(), job.sweep_samplers.end(), Sampler::Vegas) !=
      job.sweep_samplers.end())
    c.error(line_of(*in.t.get("sweep")), in.key("sweep.samplers"),
            "vegas does not run a job of components yet: sweep the other samplers");
  if (it.covariance && job.sampler == Sampler::Plain &&
      it.components > kMaxPlainCovarianceComponents)
    c.error(line_of(*in.t.get("covariance")), in.key("covariance"),
            "with the plain sampler the covariance of " + std::to_string(it.components) +
                " components keeps too many co-moments per sample (the limit is " +
                std::to_string(kMaxPlainCovarianceComponents) +
                " components): use sampler = \"stratified\", \"latin\" or \"sobol\", whose "
                "covariance comes from their batches");
}

// A grid's `samples` are each point's (checked above as one job's): the
// job's are all of them.
void spread_grid(const JobInput& in, Job& job) {
  Grid& g = job.integral().grid;
  if (g.empty() || !in.c.ok) return;
  if (job.samples > std::numeric_limits<std::uint64_t>::max() / g.size()) {
    in.c.error(line_of(*in.t.get("grid")), in.key("grid"),
               std::to_string(g.size()) + " points of " + std::to_string(job.samples) +
                   " samples overflow a 64-bit count; lower samples");
    return;
  }
  g.point_samples = job.samples;
  job.samples *= g.size();
  job.requested_samples *= g.size();
}

// The tabulated pilot, the batch, and a vegas job's iterations, where the
// config leaves them to strata; then whole batches.
void fill_defaults(Job& job) {
  if (job.integral().importance.method == Importance::Method::Tabulated &&
      job.integral().importance.pilot == 0)
    job.integral().importance.pilot = default_pilot(job.samples);
  if (job.sampler == Sampler::Vegas && job.samples > 0) {
    job.split_vegas();
  } else if (!job.batch_given && job.samples > 0) {
    job.batch = default_batch(job.samples, job.sampler, job.has_target());
  }
  job.round_to_batches();
}

// Every vegas iteration needs enough samples to estimate from and to train
// its map, and must fit one launch. Only for a job without other problems,
// whose split is then the real one.
void check_vegas_iterations(const JobInput& in, const Job& job) {
  Ctx& c = in.c;
  if (job.sampler != Sampler::Vegas) return;
  if (c.ok && job.vegas_smallest_iteration() < kMinVegasIteration)
    c.error(job.line, in.key("samples"),
            "a vegas job needs at least " + std::to_string(kMinVegasIteration) +
                " samples in each iteration, and samples = " + std::to_string(job.samples) +
                " gives " + std::to_string(job.integral().vegas.warmup_samples) + " to each of " +
                std::to_string(job.integral().vegas.warmup) + " warm-up iterations and " +
                std::to_string(job.batch) + " to each of " +
                std::to_string(job.integral().vegas.iterations) +
                "; raise samples (or lower iterations, warmup or warmup_fraction)");
  if (c.ok && job.integral().vegas.bins > 0 &&
      static_cast<std::uint64_t>(job.integral().vegas.bins) * 2 > job.vegas_smallest_iteration()) {
    const toml::node* n = in.t.get("bins");
    c.error(n ? line_of(*n) : job.line, in.key("bins"),
            std::to_string(job.integral().vegas.bins) + " intervals need at least " +
                std::to_string(2 * job.integral().vegas.bins) +
                " samples in each iteration to train them, and the smallest has " +
                std::to_string(job.vegas_smallest_iteration()) +
                "; lower bins (or leave it out: the default fits the samples) or raise samples");
  }
  if (c.ok && job.vegas_largest_iteration() > kMaxBatch)
    c.error(job.line, in.key("samples"),
            "a vegas iteration may hold at most 2^31 samples, and samples = " +
                std::to_string(job.samples) + " gives " +
                std::to_string(job.vegas_largest_iteration()) +
                " to one; raise iterations or warmup, or lower samples");
}

// A replicated sampler's error comes from the spread of its batches. (A
// vegas job's comes from each iteration itself: one is allowed, and its
// result says that nothing checks it.)
void check_batches(const JobInput& in, const Job& job) {
  if (!in.c.ok || !is_replicated(job.sampler) || job.sampler == Sampler::Vegas ||
      job.batches() >= 2)
    return;
  const toml::node* n = in.t.get("batch");
  in.c.error(n ? line_of(*n) : job.line, in.key("batch"),
             std::string("a ") + to_string(job.sampler) +
                 " job needs at least 2 batches to estimate its error from their spread "
                 "(samples = " +
                 std::to_string(job.samples) + ", batch = " + std::to_string(job.batch) +
                 "); lower batch or raise samples");
}

}  // namespace

void resolve_job(const JobInput& in, Job& job) {
  check_importance_args(in, job);
  // The vegas keys are read here, after the check above, so that a job's
  // problems keep the order they are listed in (the clash of t and u before
  // a vegas key's).
  read_vegas_keys(in, job);
  check_vegas_job(in, job);
  check_grid_job(in, job);
  check_component_job(in, job);
  fill_defaults(job);
  check_vegas_iterations(in, job);
  check_batches(in, job);
  spread_grid(in, job);
}

}  // namespace strata::cfg
