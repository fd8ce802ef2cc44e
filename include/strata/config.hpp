#pragma once
// Reads TOML job configs into Jobs. Every problem in every file is collected
// before anything runs, and each names the file, line and key with the reason.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "strata/error.hpp"
#include "strata/job.hpp"

namespace strata {

// Command-line values that replace the configs' own.
struct Overrides {
  std::optional<std::uint64_t> seed;
  std::optional<std::uint64_t> samples;
  std::optional<Sampler> sampler;
  // An integrate job's; a render job has no precision of its own.
  std::optional<Precision> precision;
};

constexpr int kMaxDims = 1024;
// Limits on what a config may hold, each refused with the limit and the size
// found (docs/CONFIG.md; the build times near them are in PERFORMANCE.md):
// an integrand's or importance expression's text, a
// job's name, a parameter's name, the parameters of a job, and the path of a
// config or out directory.
constexpr std::size_t kMaxSourceBytes = 16 * 1024;
// Prefix operators and casts in a row (!!!x, (real)(real)x) in that text.
constexpr int kMaxPrefixRun = 256;
constexpr std::size_t kMaxJobName = 200;
constexpr std::size_t kMaxParamName = 64;
constexpr std::size_t kMaxParams = 256;
// Points of a [job.grid] at most.
constexpr std::size_t kMaxGridPoints = 100000;
// Components of a vector-valued integrand, and of one whose plain sampler
// keeps the co-moments of every pair of them per vector lane (covariance).
constexpr int kMaxComponents = 64;
constexpr int kMaxPlainCovarianceComponents = 16;
constexpr std::size_t kMaxPathBytes = 4096;
constexpr std::uint64_t kMaxBatch = std::uint64_t{1} << 31;
constexpr std::uint64_t kDefaultBatch = std::uint64_t{1} << 20;
// The fewest samples of one vegas iteration, and the most map intervals.
constexpr std::uint64_t kMinVegasIteration = 64;
constexpr int kMaxVegasBins = 4096;

// A vegas job's Sobol' nets (VegasPoints; integrate/vegas.hpp has the
// reasons): the probe's nets, the fewest points of one of them, and of one
// of the nets that take the averaged samples.
constexpr std::uint64_t kVegasProbeNets = 16;
constexpr std::uint64_t kMinVegasProbeNet = 512;
constexpr std::uint64_t kMinVegasNet = 1024;
// The points of each probe net of an "auto" vegas job whose warm-up
// iterations have `warmup_samples` each: the largest power of two that fits
// kVegasProbeNets times into one, or 0 (no probe) below kMinVegasProbeNet.
constexpr std::uint64_t vegas_probe_net(std::uint64_t warmup_samples) {
  const std::uint64_t net = std::bit_floor(warmup_samples / kVegasProbeNets);
  return net >= kMinVegasProbeNet ? net : 0;
}

// The batch of a job that sets none: 2^20, or fewer so that there are at
// least 16 batches to estimate the error from; for sobol, a power of two, so
// that each batch is a whole (t, m, s)-net.
// With a target error, samples is a ceiling and batches are smaller (up to
// samples/256), so that a run may stop at a sixteenth of it.
constexpr std::uint64_t default_batch(std::uint64_t samples, Sampler s = Sampler::Plain,
                                      bool target = false) {
  const std::uint64_t b =
      std::max<std::uint64_t>(1, std::min(kDefaultBatch, samples / (target ? 256 : 16)));
  return s == Sampler::Sobol ? std::bit_floor(b) : b;
}

// The samples per pixel of one pass of a render job that sets none: about
// 2^18 samples over the image (enough work for a launch, passes short
// enough to show progress), at least 1 and at most spp.
constexpr std::uint64_t default_spp_per_pass(std::uint64_t spp, std::uint64_t pixels) {
  constexpr std::uint64_t kPassSamples = std::uint64_t{1} << 18;
  return std::max<std::uint64_t>(1, std::min(spp, (kPassSamples + pixels - 1) / pixels));
}

// The averaged iterations of a vegas job that sets none: 2 in one or two
// dimensions, where the map has settled in the warm-up and splitting the
// samples over more iterations only costs depth of stratification; 5 from
// three on, where the map still improves over them and chi^2 wants degrees
// of freedom (docs/SAMPLERS.md has the figures).
constexpr int default_vegas_iterations(int dims) { return dims <= 2 ? 2 : 5; }

// Why `name` cannot be a job's name, or "" when it can: a job's name names
// its files inside an out dir (<name>.json and what is written beside it),
// so it is a plain file name, never a path. Configs and `strata merge` (for
// the jobs that partial results carry) hold names to this one rule.
std::string job_name_problem(const std::string& name);

// Parses one config's text; appends problems to `issues` and returns the jobs
// that were valid.
std::vector<Job> parse_config(std::string_view text, const std::string& file,
                              const Overrides& overrides, std::vector<ConfigIssue>& issues);

struct LoadedConfigs {
  std::vector<Job> jobs;  // the valid ones
  std::vector<ConfigIssue> issues;
  std::size_t files = 0;
};

// Reads and parses every file (a directory stands for the *.toml files in it,
// in name order) and checks names are unique across them. Returns the valid
// jobs and every problem; throws nothing for a bad config.
LoadedConfigs read_configs(const std::vector<std::string>& paths, const Overrides& overrides);

// read_configs, throwing ConfigError listing every problem if there is any.
std::vector<Job> load_configs(const std::vector<std::string>& paths, const Overrides& overrides);

// The known key closest to `key` (edit distance), or "" if none is close.
std::string closest_key(std::string_view key, const std::vector<std::string>& known);

}  // namespace strata
