#include "integrate/integrate_job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cl/kernel_source.hpp"
#include "core/comoments.hpp"
#include "core/tallies.hpp"
#include "integrate/built_job.hpp"
#include "integrate/grid_job.hpp"
#include "integrate/integrator.hpp"
#include "integrate/vegas_integrator.hpp"
#include "integrate/vegas_job.hpp"
#include "rng/grid.hpp"

namespace strata {
namespace {

// Batches of samples, merged into one tally by Chan's formula.
class IntegrateJob : public BuiltJob {
 public:
  using BuiltJob::BuiltJob;
  std::uint64_t batches() const override { return job().batches(); }
  Capabilities can() const override { return {true, true, true}; }
  std::string describe() const override {
    const Job& j = job();
    const int k = j.integral().components;
    return std::to_string(j.samples) + " samples in " + std::to_string(j.batches()) + " batches" +
           (k > 1 ? " of " + std::to_string(k) + " components" : std::string()) + build_words();
  }
  void warm_up() override {
    strata::warm_up(device_, build_, wg_);
    info_.seconds = build_.build_seconds;
  }
  std::unique_ptr<PreparedJob> rebind(const Job& j) const override {
    return std::make_unique<IntegrateJob>(device_, rebuilt_for(j), wg_);
  }
  std::string refusal(const Job& j) const override {
    if (!is_replicated(j.sampler) || j.batches() >= 2) return "";
    return "at " + std::to_string(j.samples) + " samples it has fewer than 2 batches of " +
           std::to_string(j.batch) + ", which a " + to_string(j.sampler) +
           " job needs to estimate its error; lower batch or raise the sample count";
  }
  std::unique_ptr<Reduction> start() const override { return integrate_reduction(job()); }
  std::unique_ptr<Reduction> restore(const nlohmann::json& saved) const override {
    return std::make_unique<Tallies>(restore_integral_tallies(job(), saved));
  }
  std::uint64_t run(std::uint64_t first, std::uint64_t end, Reduction& r,
                    const BatchHooks& hooks) override {
    Tallies& t = dynamic_cast<Tallies&>(r);
    if (t.size() == 1) return run_kernel(first, end, t[0], t, hooks);
    // Components: each batch's record into every tally (and the pairs'
    // co-moments) as it merges; the integrator's own reducer, of the first
    // component alone, is not the result.
    Reducer first_component;
    return run_kernel(first, end, first_component, t, hooks,
                      [&](std::uint64_t, const BatchRecord& rec) { t.add(rec); });
  }
  std::uint64_t work(std::uint64_t first, std::uint64_t end) const override {
    const Job& j = job();
    end = std::min(end, j.batches());
    if (first >= end) return 0;
    return std::min(end * j.batch, j.samples) - first * j.batch;
  }
  bool target_met(const Reduction& r) const override { return integrate_target_met(job(), r); }
  Result result(const Reduction& r) const override {
    Result res = integrate_result(job(), r);
    add_provenance(res);
    return res;
  }
};

}  // namespace

bool integrate_target_met(const Job& job, const Reduction& r) {
  if (!job.has_target() || !job.integral().grid.empty()) return false;
  return tallies_target_met(job, dynamic_cast<const Tallies&>(r));
}

bool tallies_target_met(const Job& job, const Tallies& t) {
  if (!job.has_target()) return false;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (!target_met(job, t[k])) return false;
  return true;
}

std::unique_ptr<Reduction> integrate_reduction(const Job& job) {
  if (job.sampler == Sampler::Vegas)
    throw std::runtime_error("a vegas job's iterations are not replayed: it runs whole");
  if (!job.integral().grid.empty()) return grid_reduction(job);
  return std::make_unique<Tallies>(integral_tallies(job));
}

Tallies integral_tallies(const Job& job) {
  const auto k = static_cast<std::size_t>(job.integral().components);
  if (k > 1 && job.integral().covariance) return Tallies::with_covariance(k, integrate_cross(job));
  return Tallies(k);
}

Tallies restore_integral_tallies(const Job& job, const nlohmann::json& saved) {
  const auto k = static_cast<std::size_t>(job.integral().components);
  if (k > 1 && job.integral().covariance)
    return Tallies::restore_with_covariance(saved, k, integrate_cross(job));
  return Tallies::restore(saved, k);
}

std::shared_ptr<const ComponentEstimates> component_estimates(const Job& j, const Tallies& t) {
  auto c = std::make_shared<ComponentEstimates>();
  std::vector<double> diagonal;
  for (std::size_t k = 0; k < t.size(); ++k) {
    c->components.push_back(t[k].finish(j.sampler, j.estimate_scale()));
    diagonal.push_back(c->components.back().standard_error * c->components.back().standard_error);
  }
  if (!j.integral().covariance) return c;
  const ReducerState& s = t[0].state();
  const double n = s.samples.n, scale = j.estimate_scale();
  const bool plain = !is_replicated(j.sampler);
  const double dof = plain ? n - 1 : static_cast<double>(s.nonempty) - 1;
  const double factor = n > 0 && dof > 0 ? scale * scale / (dof * n) : NAN;
  c->covariance =
      symmetric_matrix(diagonal, plain ? t.sample_comoments() : t.batch_comoments(), factor);
  return c;
}

Result integrate_result(const Job& j, const Reduction& r) {
  if (!j.integral().grid.empty()) return grid_result(j, r);
  const Tallies& t = dynamic_cast<const Tallies&>(r);
  Result res;
  res.job = j;
  res.estimate = t[0].finish(j.sampler, j.estimate_scale());
  if (t.size() > 1) {
    // The components' estimates are the result; the shared counts stay.
    res.components = component_estimates(j, t);
    Estimate& e = res.estimate;
    e.estimate = e.standard_error = e.variance = NAN;
    e.ci95_lo = e.ci95_hi = NAN;
  }
  res.next_batch = t.merged();
  res.converged = integrate_target_met(j, r);
  res.complete = res.converged || res.next_batch >= j.batches();
  res.sampler_params = sampler_params(j);
  res.warnings = integrate_warnings(j, res.components ? res.components->components[0] : res.estimate,
                                    res.converged);
  // Another component's own (single precision's resolution), once each.
  for (std::size_t k = 1; res.components && k < res.components->components.size(); ++k)
    for (std::string& w : integrate_warnings(j, res.components->components[k], res.converged))
      if (std::find(res.warnings.begin(), res.warnings.end(), w) == res.warnings.end())
        res.warnings.push_back(std::move(w));
  return res;
}

std::unique_ptr<PreparedJob> prepare_integrate(Device& device, ProgramCache& cache, const Job& job,
                                               std::size_t work_group_size) {
  const Importance::Method m = job.integral().importance.method;
  if (job.sampler == Sampler::Vegas &&
      (m == Importance::Method::Rejection || m == Importance::Method::Tabulated))
    throw std::runtime_error(std::string(to_string(m)) +
                             " importance and vegas do not compose (vegas adapts its own "
                             "density); use another sampler");
  IntegrateBuild b = prepare(device, cache, job);
  if (job.sampler == Sampler::Vegas) return make_vegas_job(device, std::move(b), work_group_size);
  if (!job.integral().grid.empty()) return make_grid_job(device, std::move(b), work_group_size);
  return std::make_unique<IntegrateJob>(device, std::move(b), work_group_size);
}

// What the sampler made of the job's batches.
nlohmann::json sampler_params(const Job& job) {
  switch (job.sampler) {
    case Sampler::Plain:
      return nlohmann::json::object();
    case Sampler::Stratified: {
      const GridLayout L = plan_grid(job.batch, job.point_dims());
      return {{"cells", L.cells},
              {"cells_per_axis", L.radix},
              {"per_cell", L.per_cell},
              {"cells_with_extra_sample", L.extra}};
    }
    case Sampler::Latin:
      return {{"slices_per_axis", job.batch}};
    case Sampler::Vegas:
      return {{"iterations", job.integral().vegas.iterations},
              {"warmup", job.integral().vegas.warmup},
              {"samples_per_iteration", job.batch},
              {"bins", vegas_bins(job)},
              {"alpha", job.integral().vegas.alpha},
              {"beta", job.integral().vegas.beta}};
    case Sampler::Sobol:
      return {{"points_per_batch", job.batch},
              {"direction_numbers", "Joe-Kuo new-joe-kuo-6.21201"},
              {"scramble", "random linear matrix and digital shift, new per batch"}};
  }
  return nlohmann::json::object();
}

std::vector<std::string> integrate_warnings(const Job& job, const Estimate& e, bool converged) {
  std::vector<std::string> warnings;
  if (e.nonfinite > 0)
    warnings.push_back(std::to_string(e.nonfinite) +
                       " samples were NaN or Inf and were left out of the estimate; if the "
                       "integrand is singular there, the estimate is biased");
  if (job.requested_samples && job.sampler == Sampler::Vegas)
    warnings.push_back(
        "samples rounded down from " + std::to_string(job.requested_samples) + " to " +
        std::to_string(job.samples) + " (" + std::to_string(job.integral().vegas.warmup) +
        " warm-up iterations of " + std::to_string(job.integral().vegas.warmup_samples) +
        (job.integral().vegas.probe_samples
             ? ", a probe of " + std::to_string(job.integral().vegas.probe_samples)
             : std::string()) +
        " and " + std::to_string(job.integral().vegas.iterations) + " of " +
        std::to_string(job.batch) + ")");
  else if (job.requested_samples)
    warnings.push_back("samples rounded down from " + std::to_string(job.requested_samples) +
                       " to " + std::to_string(job.samples) + " (" + std::to_string(job.batches()) +
                       " whole batches of " + std::to_string(job.batch) + "): a " +
                       to_string(job.sampler) + " job's error comes from alike batches");
  if (job.has_target() && !converged)
    warnings.push_back("the target error was not reached within " + std::to_string(job.samples) +
                       " samples; raise samples (the ceiling) or loosen the target");
  // A normalized pdf below max keeps 1 / (max * measure) of the candidates;
  // more than 5 binomial sigmas away from that, it is not both.
  if (job.integral().importance.method == Importance::Method::Rejection && e.attempts > 0) {
    const double want = 1 / (job.integral().importance.max * job.measure());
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
  if (job.integral().precision == Precision::Single && std::isfinite(e.standard_error) &&
      e.standard_error < kSingleResolution * std::abs(e.estimate))
    warnings.push_back(
        "the standard error is below single precision's resolution (about 1e-6 of the "
        "estimate): rounding in the integrand may bias the estimate by more than that; use "
        "precision = \"double\"");
  return warnings;
}

}  // namespace strata
