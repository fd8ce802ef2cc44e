#include "strata/result.hpp"

#include <cmath>
#include <cstdio>

#include "core/atomic_file.hpp"
#include "rng/stratify.hpp"
#include "integrate/vegas_integrator.hpp"
#include "strata/version.hpp"

namespace strata {
namespace {
// JSON has no NaN or Inf: such values become null.
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// What the sampler made of the job's batches.
nlohmann::json sampler_params(const Job& job) {
  switch (job.sampler) {
    case Sampler::Plain:
      return nlohmann::json::object();
    case Sampler::Stratified: {
      const StrataLayout L = plan_strata(job.batch, job.point_dims());
      return {{"cells", L.strata},
              {"cells_per_axis", L.radix},
              {"per_cell", L.per_stratum},
              {"unstratified_per_batch", job.batch - L.stratified}};
    }
    case Sampler::Latin:
      return {{"slices_per_axis", job.batch}};
    case Sampler::Vegas:
      return {{"iterations", job.vegas.iterations}, {"warmup", job.vegas.warmup},
              {"samples_per_iteration", job.batch}, {"bins", vegas_bins(job)},
              {"alpha", job.vegas.alpha},           {"beta", job.vegas.beta}};
    case Sampler::Sobol:
      return {{"points_per_batch", job.batch},
              {"direction_numbers", "Joe-Kuo new-joe-kuo-6.21201"},
              {"scramble", "random linear matrix and digital shift, new per batch"}};
  }
  return nlohmann::json::object();
}
}  // namespace

RunInfo run_info(const PreparedJob& pj, const DeviceInfo& device) {
  RunInfo i;
  i.build_seconds = pj.build_seconds;
  i.lanes = pj.width;
  i.cache = pj.cache;
  i.device = device.name;
  return i;
}

nlohmann::json result_json(const Job& job, const Estimate& e, const RunInfo& info) {
  nlohmann::json r = {
      {"name", job.name},
      {"type", job.type},
      {"sampler", to_string(job.sampler)},
      {"precision", to_string(job.precision)},
      {"dims", job.dims},
      {"domain", to_string(job.domain)},
      {"samples", job.samples},
      {"batch", job.batch},
      {"batches", e.batches},
      {"estimate", num(e.estimate)},
      {"stderr", num(e.stderr_)},
      {"variance", num(e.variance)},
      {"ci95", {num(e.ci95_lo), num(e.ci95_hi)}},
      {"ci95_factor", num(e.ci95_factor)},
      {"used", e.used},
      {"nonfinite", e.nonfinite},
      {"seconds", info.seconds},
      {"samples_per_second", info.seconds > 0
                                 ? num(static_cast<double>(e.used + e.nonfinite) / info.seconds)
                                 : nlohmann::json()},
      // Comparable across samplers at equal time: 1 / (stderr^2 seconds).
      {"efficiency", info.seconds > 0 && e.stderr_ > 0
                         ? num(1 / (e.stderr_ * e.stderr_ * info.seconds))
                         : nlohmann::json()},
      {"sampler_params", sampler_params(job)},
      {"kernel_build_seconds", info.build_seconds},
      {"kernel_lanes", info.lanes},
      {"kernel_cache", info.cache},
      {"device", info.device},
      {"resumes", info.resumes},
      {"seed", job.seed},
      {"strata_version", kVersion},
      {"config", job.file},
      {"config_hash", job.hash()},
  };
  if (job.has_target()) {
    // samples is what ran; max_samples the ceiling it had.
    r["samples"] = e.used + e.nonfinite;
    r["max_samples"] = job.samples;
    r["converged"] = info.converged;
    if (job.target_rel) r["target_rel_error"] = *job.target_rel;
    if (job.target_abs) r["target_abs_error"] = *job.target_abs;
    r["min_batches"] = kMinTargetBatches;
  }
  if (job.importance.method == Importance::Method::Tabulated) {
    r["pilot_samples"] = job.importance.pilot;
    r["importance"] = {
        {"method", "tabulated"}, {"bins", job.importance.bins}, {"floor", job.importance.floor}};
  }
  if (job.importance.method == Importance::Method::Rejection) {
    // Samples kept per candidate drawn: 1 / (max * measure of the domain)
    // when pdf is normalized and below max.
    r["attempts"] = e.attempts;
    r["acceptance"] =
        e.attempts ? num(static_cast<double>(e.used + e.nonfinite) / e.attempts) : nlohmann::json();
  }
  if (job.exact) {
    r["exact"] = *job.exact;
    r["error"] = num(e.estimate - *job.exact);
  }
  nlohmann::json warnings = nlohmann::json::array();
  if (e.nonfinite > 0)
    warnings.push_back(std::to_string(e.nonfinite) +
                       " samples were NaN or Inf and were left out of the estimate; if the "
                       "integrand is singular there, the estimate is biased");
  if (job.requested_samples && job.sampler == Sampler::Vegas)
    warnings.push_back(
        "samples rounded down from " + std::to_string(job.requested_samples) + " to " +
        std::to_string(job.samples) + " (" + std::to_string(job.vegas.warmup) +
        " warm-up iterations of " + std::to_string(job.vegas.warmup_samples) + " and " +
        std::to_string(job.vegas.iterations) + " of " + std::to_string(job.batch) + ")");
  else if (job.requested_samples)
    warnings.push_back("samples rounded down from " + std::to_string(job.requested_samples) +
                       " to " + std::to_string(job.samples) + " (" + std::to_string(job.batches()) +
                       " whole batches of " + std::to_string(job.batch) + "): a " +
                       to_string(job.sampler) + " job's error comes from alike batches");
  if (job.has_target() && !info.converged)
    warnings.push_back("the target error was not reached within " + std::to_string(job.samples) +
                       " samples; raise samples (the ceiling) or loosen the target");
  // A normalized pdf below max keeps 1 / (max * measure) of the candidates;
  // more than 5 binomial sigmas away from that, it is not both.
  if (job.importance.method == Importance::Method::Rejection && e.attempts > 0) {
    const double want = 1 / (job.importance.max * job.measure());
    const double got = static_cast<double>(e.used + e.nonfinite) / e.attempts;
    const double sd = std::sqrt(std::max(want * (1 - want), 0.0) / e.attempts);
    if (std::abs(got - want) > 5 * sd + 1e-12) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "the acceptance, %.6g, is not 1 / (max * measure) = %.6g", got,
                    want);
      warnings.push_back(std::string(buf) +
                         ": the pdf is not normalized over the domain, or exceeds max somewhere; "
                         "either way the estimate is biased");
    }
  }
  // Single precision resolves about 7 digits: below that, rounding in the
  // integrand biases the estimate by more than its standard error says.
  if (job.precision == Precision::Single && std::isfinite(e.stderr_) &&
      e.stderr_ < kSingleResolution * std::abs(e.estimate))
    warnings.push_back(
        "the standard error is below single precision's resolution (about 1e-6 of the "
        "estimate): rounding in the integrand may bias the estimate by more than that; use "
        "precision = \"double\"");
  r["warnings"] = warnings;
  return r;
}

void add_vegas_fields(nlohmann::json& r, const Job& job, const VegasOutcome& o) {
  r["batches"] = o.iterations.size();
  r["chi2_dof"] = num(o.average.chi2_dof);
  r["chi2_p"] = num(o.average.q);
  r["reliable"] = o.reliable;
  r["sampler_params"]["hypercubes"] = o.strata.hypercubes;
  r["sampler_params"]["hypercubes_per_axis"] = o.strata.per_axis;
  nlohmann::json its = nlohmann::json::array();
  for (std::size_t i = 0; i < o.iterations.size(); ++i) {
    const auto& it = o.iterations[i];
    its.push_back({{"estimate", num(it.estimate)},
                   {"stderr", num(it.stderr_)},
                   {"samples", it.samples},
                   {"nonfinite", it.nonfinite},
                   {"averaged", static_cast<int>(i) >= job.vegas.warmup}});
  }
  r["iterations"] = its;
  for (const auto& d : o.doubts) r["warnings"].push_back("not reliable: " + d);
}

std::filesystem::path write_result(const std::filesystem::path& out_dir, const std::string& name,
                                   const nlohmann::json& result) {
  const auto path = out_dir / (name + ".json");
  write_file_atomic(path, result.dump(2) + "\n");
  return path;
}

}  // namespace strata
