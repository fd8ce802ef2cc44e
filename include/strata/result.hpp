#pragma once
// What running a job gives back: the numbers, how they came about and what
// to doubt about them, as values. Writing them to a file is a separate step
// (the CLI's <out>/<name>.json).
#include <array>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "strata/job.hpp"

namespace strata {

struct Estimate {
  double estimate = 0;
  double standard_error = 0;
  double variance = 0;  // of the per-sample estimator (volume included)
  double ci95_lo = 0, ci95_hi = 0;
  double ci95_factor = 0;  // the interval is estimate +- factor * standard_error
  std::uint64_t used = 0;  // finite samples that went into the estimate
  std::uint64_t nonfinite = 0;
  std::uint64_t batches = 0;
  std::uint64_t attempts = 0;  // rejection: candidates drawn (0 otherwise)
};

// A vegas job's iterations and what they say of one another.
struct VegasIterationResult {
  double estimate = 0, standard_error = 0;  // over the job's domain
  std::uint64_t samples = 0, nonfinite = 0;
  bool averaged = false;  // one of the iterations the estimate averages
};
struct VegasSummary {
  double chi2_dof = 0, chi2_p = 1;
  bool reliable = false;
  std::vector<std::string> doubts;  // why not, when not
  std::uint64_t hypercubes = 0;
  int hypercubes_per_axis = 0;
  std::vector<VegasIterationResult> iterations;  // warm-up first
};

// A render's image, row by row from the top left: per pixel the mean
// radiance and the variance of that mean (R, G, B), and the samples it took
// (finite or not).
struct Image {
  int width = 0, height = 0;
  std::vector<float> mean, variance;  // 3 per pixel
  std::vector<std::uint32_t> spp;
  std::array<double, 3> mean_rgb{}, standard_error_rgb{};  // of the image's mean
  std::uint64_t paths = 0, nonfinite = 0;
  std::uint64_t converged = 0;  // adaptive: pixels that met the target before the ceiling
};

// A vector-valued integral's estimates (Integral::components), one per
// component, all of the same samples; with covariance, the K x K covariance
// of those estimates row by row (its diagonal their squared standard
// errors).
struct ComponentEstimates {
  std::vector<Estimate> components;
  std::vector<double> covariance;
};

// A grid job's estimates (Grid), one per point in the grid's order; of a
// vector-valued integral, each point's components too (its Estimate then
// holds only the counts).
struct GridEstimates {
  std::vector<Estimate> points;
  std::vector<ComponentEstimates> components;  // per point, with components
  // With a target error: whether each point met it before its ceiling.
  std::vector<bool> converged;
};

struct Result {
  Job job;  // as resolved
  Estimate estimate;
  // Whether every batch ran (or the run stopped at its target); false when
  // it was stopped, and next_batch is where it would go on.
  bool complete = false;
  std::uint64_t next_batch = 0;
  bool converged = false;  // a target error was met before the ceiling
  // What the sampler made of the batches (cells, slices, bins, ...).
  nlohmann::json sampler_params = nlohmann::json::object();
  std::vector<std::string> warnings;
  std::optional<VegasSummary> vegas;
  // A render's image; its estimate is the image's mean radiance (the
  // average of R, G and B over every pixel).
  std::shared_ptr<const Image> image;
  // A grid's estimates per point; its estimate is then none (NaN), with
  // the samples of every point.
  std::shared_ptr<const GridEstimates> grid;
  // A vector-valued integral's estimates; its estimate is then none (NaN),
  // with the samples they share.
  std::shared_ptr<const ComponentEstimates> components;

  double seconds = 0;  // of sampling, over every resumed run or merged shard
  double build_seconds = 0;
  int lanes = 1;
  std::string cache = "compiled";  // where the kernel came from
  std::string device;
  std::uint64_t resumes = 0;  // times the run went on from a checkpoint
};

}  // namespace strata
