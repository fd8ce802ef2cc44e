#pragma once
// A job: the plain, fully resolved description of one [[job]] table, with
// every default filled in. Everything downstream (kernel source, plan, result)
// is a function of a Job, and its hash names it in results and caches.
#include <algorithm>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "strata/render.hpp"

namespace strata {

// A job with a target error runs at least this many batches before it may
// stop: with fewer, the batch-means error on batches - 1 degrees of freedom
// is itself too uncertain (about 18% relative spread at 16) and a run would
// stop on an early under-estimate too often.
constexpr std::uint64_t kMinTargetBatches = 16;

// The values are the kernels' numbers (kernels/common/shared.h; the kernel
// source assembly checks that they agree, as it does Domain's and
// Importance::Method's).
enum class Sampler { Plain = 0, Stratified = 1, Latin = 2, Sobol = 3, Vegas = 4 };
enum class Precision { Single, Double };

// Where the integral is taken. A domain maps the point set's unit cube onto
// itself, so every sampler works on every domain. The values are the
// kernels' numbers, as are Importance::Method's.
enum class Domain { Box = 0, Hemisphere = 1, Sphere = 2, Simplex = 3 };
const char* to_string(Domain d);
std::optional<Domain> domain_from_string(std::string_view name);

// Importance sampling: the point set places u in the unit cube, the method
// warps u into x with density p, and each sample is f(x) / p(x).
struct Importance {
  enum class Method { None = 0, Cosine = 1, InverseCdf = 2, Rejection = 3, Tabulated = 4 };
  Method method = Method::None;
  double exponent = 1;  // cosine: p proportional to cos^exponent of the angle to z
  // inverse_cdf: OpenCL C expressions of t (the density on an axis, over its
  // [lower, upper]) and of u (its inverse CDF), one for every axis or one
  // per axis; where each was written, for compiler messages.
  std::vector<std::string> pdf, inverse_cdf;
  std::vector<int> pdf_lines, inverse_cdf_lines;
  // rejection: pdf[0] is an expression of the point x, normalized over the
  // domain, and `max` a bound on it.
  double max = 0;
  // tabulated: a pilot of `pilot` samples histograms |f| on `bins` equal
  // intervals per axis; the density mixes in `floor` of the uniform one.
  int bins = 64;
  std::uint64_t pilot = 0;  // resolved: the config's, or default_pilot(samples)
  double floor = 0.05;
};
const char* to_string(Importance::Method m);
// The pilot of a tabulated job of n samples that sets none: a tenth of them,
// between 2^14 and 2^22.
std::uint64_t default_pilot(std::uint64_t samples);

// The keys of a vegas job (docs/SAMPLERS.md). The warm-up iterations share
// warmup_fraction of the samples and only train the map; the other
// iterations split the rest evenly and are averaged into the estimate.
// What the averaged samples are (docs/SAMPLERS.md, vegas): `random`, the
// VEGAS+ iterations; `sobol`, scrambled Sobol' nets through the map the
// warm-up trained; `auto`, whichever of those (and nets on the uniform map)
// a probe after the first averaged iteration finds the least variance per
// sample in.
enum class VegasPoints { Auto, Random, Sobol };
const char* to_string(VegasPoints p);
std::optional<VegasPoints> vegas_points_from_string(std::string_view name);
struct VegasSettings {
  VegasPoints points = VegasPoints::Auto;
  int iterations = 0;                // averaged; 0: default_vegas_iterations, set by split_vegas
  int warmup = 5;                    // train the map only
  double warmup_fraction = 0.1;      // of samples, for all the warm-up iterations
  double max_warmup_fraction = 0.5;  // of samples, for a warm-up that goes on while the map moves
  int bins = 0;                      // map intervals per axis; 0: chosen with the hypercubes
  double alpha = 1.0;                // damping of the map's refinement (0: none)
  double beta = 0.75;                // damping of the samples' allocation to hypercubes (0: even)
  std::uint64_t warmup_samples = 0;  // per warm-up iteration, set by Job::split_vegas
  // points = "auto": the probe's samples (two sets of kVegasProbeNets nets),
  // taken from the averaged ones; set by Job::split_vegas, 0 when no probe runs
  std::uint64_t probe_samples = 0;
  int total_iterations() const { return iterations + warmup; }
};

const char* to_string(Sampler s);
// The sampler a config or the command line names, or nullopt.
std::optional<Sampler> sampler_from_string(std::string_view name);
// Every sampler's name, for messages.
const std::vector<std::string>& sampler_names();
// Plain samples are independent, and their error comes from their spread.
// Every other sampler makes each batch one randomized replicate whose points
// depend on one another: its error comes from the spread of batch means, so
// it needs at least 2 batches. (A vegas job's batches are its iterations.)
inline bool is_replicated(Sampler s) { return s != Sampler::Plain; }
// Whether a sampler's batches stay the same as its sample count grows, so
// that a run of N samples is the first batches of one of more: plain's at
// any batch, a replicated sampler's when the config fixes the batch, never
// vegas's iterations, which are cut from the whole count.
inline bool batches_extend(Sampler s, bool batch_given) {
  return s != Sampler::Vegas && (s == Sampler::Plain || batch_given);
}
const char* to_string(Precision p);

// A named constant visible to the integrand.
struct Param {
  std::string name;
  bool is_integer = false;
  std::int64_t integer = 0;
  double real = 0;
};

// A parameter grid ([job.grid]): the integral at every point of the
// Cartesian product of its parameters' values, each point its own integral
// with its own estimate, from one program. The grid's parameters are real
// constants of the integrand, like params (and listed among them, at the
// first point's values); each point's values reach the kernel in its row of
// the job's reals. Points in the product's order: the first name (names
// sorted) varies slowest.
struct Grid {
  std::vector<std::string> names;           // sorted
  std::vector<std::vector<double>> points;  // each point's values, in names' order
  // Every point draws the same sample points (the same RNG indices and
  // scrambles): differences between points then have far smaller errors.
  bool common_random_numbers = false;
  // The samples of each point, whole batches (the config's `samples`); the
  // job's samples are every point's, its batches the points' in turn.
  std::uint64_t point_samples = 0;
  bool empty() const { return names.empty(); }
  std::size_t size() const { return points.size(); }
};

// What a job of type "integrate" integrates: the integrand over its
// domain, and how its samples are drawn and weighed.
struct Integral {
  int dims = 1;
  std::vector<double> lower, upper;  // the box (domain = box)
  Domain domain = Domain::Box;
  Importance importance;
  VegasSettings vegas;  // sampler = vegas
  std::string integrand;
  int integrand_line = 0;  // where the integrand's text starts in the config
  int integrand_column = 1;
  // The config's line of each line of the integrand (a TOML escape or a
  // line-ending backslash makes them differ from one per line); empty when
  // not known.
  std::vector<int> integrand_lines;
  std::vector<Param> params;  // sorted by name
  Precision precision = Precision::Double;
  std::optional<double> exact;
  Grid grid;
  // A vector-valued integrand: with components K > 1 the integrand is the
  // body of `void f(const real *x, real *out)` and writes out[0] ..
  // out[K-1], each component estimated from the same sample points. A
  // sample counts for every component or for none: one with any NaN or Inf
  // component is left out of all, so that every component has the same
  // samples and their covariance is that of the same points.
  int components = 1;
  // Report the K x K covariance of the component estimates.
  bool covariance = false;
  // With components: the true value of each (exact's array), else empty.
  std::vector<double> exact_components;
};

struct Job {
  // Where it came from, for messages and for the integrand's #line.
  std::string file;
  int line = 0;   // line of the [[job]] header
  int index = 0;  // position among the file's [[job]] tables

  std::string name;
  std::string type = "integrate";
  // What the job computes, by its type: one alternative per kind of job.
  std::variant<Integral, Render> kind;
  Integral& integral() { return std::get<Integral>(kind); }
  const Integral& integral() const { return std::get<Integral>(kind); }
  Render& render() { return std::get<Render>(kind); }
  const Render& render() const { return std::get<Render>(kind); }
  bool is_render() const { return std::holds_alternative<Render>(kind); }

  // An integral's samples; a render's samples per pixel (spp), and its
  // batch the samples per pixel of one pass.
  std::uint64_t samples = 0;
  // What the config asked for, when round_to_batches() lowered it; else 0.
  std::uint64_t requested_samples = 0;
  std::uint64_t batch = 0;
  Sampler sampler = Sampler::Stratified;
  std::uint64_t seed = 1;
  // Stop once stderr <= max(target_abs, target_rel * |estimate|), with
  // samples as the ceiling (and at least kMinTargetBatches batches).
  std::optional<double> target_rel, target_abs;
  bool has_target() const { return target_rel || target_abs; }
  // Whether the config set batch itself (sweeps then keep it); not part of
  // resolved(), since the numbers depend only on the value.
  bool batch_given = false;
  // The config's [job.sweep] table, for `strata sweep`; empty when it has
  // none. Like batch_given, not part of resolved().
  std::vector<std::uint64_t> sweep_samples;
  std::vector<Sampler> sweep_samplers;
  // Seconds a run of the job may take before it is stopped (its checkpoint
  // kept); none when unset. Run policy, not part of resolved(): changing it
  // keeps the job's hash and so its checkpoints.
  std::optional<double> time_limit;

  std::uint64_t batches() const { return (samples + batch - 1) / batch; }
  // A vegas job: batch becomes the samples of each averaged iteration and
  // vegas.warmup_samples those of each warm-up one; samples is rounded
  // down to their total (requested_samples keeps what was asked).
  void split_vegas();
  // The samples of vegas iteration `it` (warm-up ones first).
  std::uint64_t vegas_iteration_samples(int it) const {
    const VegasSettings& vegas = integral().vegas;
    return it < vegas.warmup ? vegas.warmup_samples : batch;
  }
  // The fewest and the most samples of its iterations.
  std::uint64_t vegas_smallest_iteration() const {
    const VegasSettings& vegas = integral().vegas;
    return vegas.warmup ? std::min(batch, vegas.warmup_samples) : batch;
  }
  std::uint64_t vegas_largest_iteration() const {
    const VegasSettings& vegas = integral().vegas;
    return vegas.warmup ? std::max(batch, vegas.warmup_samples) : batch;
  }
  // The job at `n` samples in batches of `batch`, rounded as a config's
  // would be (a vegas job: its iterations split afresh from n, batch unused;
  // a grid: n at each of its points).
  void resize(std::uint64_t n, std::uint64_t batch);
  // A replicated sampler's batches must be alike for their spread to be its
  // error (a short last batch of a Sobol' job is no net at all), so its
  // samples are rounded down to whole batches; plain jobs keep a short one.
  void round_to_batches();
  // The factor from the mean of the samples to the integral: the measure of
  // the domain, or 1 under importance sampling, whose f / p carries it.
  double estimate_scale() const;
  // The measure of the domain itself, importance or not.
  double measure() const;
  // Dimensions of the point set: 2 for directions, dims + 1 for the simplex
  // (its points come from dims + 1 exponential spacings), else dims.
  int point_dims() const;
  bool unit_box() const;
  // Whether a vegas job's averaged samples may be Sobol' nets through its
  // map (VegasPoints): on the box, with no importance of its own.
  bool vegas_nets_apply() const {
    return integral().domain == Domain::Box &&
           integral().importance.method == Importance::Method::None;
  }
  // The RNG stream of this job: a hash of its name, so adding or reordering
  // jobs in a config never changes another job's numbers.
  std::uint32_t stream() const;
  // Canonical description of everything that determines the numbers.
  nlohmann::json resolved() const;
  std::string hash() const;  // 16 hex digits of a hash of resolved()
};

// The Job a resolved() description stands for (file and positions empty), as
// partial results carry it to `strata merge`. Throws std::runtime_error on a
// malformed description.
Job job_from_resolved(const nlohmann::json& resolved);

}  // namespace strata
