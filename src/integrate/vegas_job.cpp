#include "integrate/vegas_job.hpp"

#include <cmath>
#include <stdexcept>

#include "integrate/built_job.hpp"
#include "integrate/integrate_job.hpp"
#include "integrate/vegas_integrator.hpp"
#include "strata/config.hpp"

namespace strata {
namespace {

// The iterations run so far; the average once they all have.
class VegasReduction : public Reduction {
 public:
  std::uint64_t merged() const override { return merged_; }
  void add(const BatchRecord&) override {
    throw std::logic_error("vegas iterations are not replayed: a vegas job runs whole");
  }
  nlohmann::json save() const override {
    throw std::logic_error("a vegas job does not checkpoint: it runs whole");
  }
  std::unique_ptr<Reduction> clone() const override {
    return std::make_unique<VegasReduction>(*this);
  }
  VegasOutcome outcome;
  std::uint64_t merged_ = 0;
};

class VegasJob : public BuiltJob {
 public:
  using BuiltJob::BuiltJob;
  std::uint64_t batches() const override {
    return static_cast<std::uint64_t>(job().integral().vegas.total_iterations());
  }
  Capabilities can() const override { return {}; }
  std::string describe() const override {
    const Job& j = job();
    return std::to_string(j.samples) + " samples in " + std::to_string(j.integral().vegas.warmup) +
           " warm-up and " + std::to_string(j.integral().vegas.iterations) +
           " averaged iterations" + build_words();
  }
  void warm_up() override {
    warm_up_vegas(device_, build_, wg_);
    if (build_.nets) {
      strata::warm_up(device_, *build_.nets, wg_);
      build_.build_seconds += build_.nets->build_seconds;
    }
    info_.seconds = build_.build_seconds;
  }
  std::unique_ptr<PreparedJob> rebind(const Job& j) const override {
    return std::make_unique<VegasJob>(device_, rebuilt_for(j), wg_);
  }
  std::string refusal(const Job& j) const override {
    const std::string at = "at " + std::to_string(j.samples) + " samples it ";
    if (j.vegas_smallest_iteration() < kMinVegasIteration)
      return at + "leaves a vegas iteration fewer than " + std::to_string(kMinVegasIteration) +
             " samples; raise the sample count";
    if (j.vegas_largest_iteration() > kMaxBatch)
      return at +
             "gives a vegas iteration more than 2^31 samples; lower the sample count, or "
             "raise iterations";
    return "";
  }
  std::unique_ptr<Reduction> start() const override { return std::make_unique<VegasReduction>(); }
  std::unique_ptr<Reduction> restore(const nlohmann::json&) const override {
    throw std::runtime_error("a vegas job does not resume: it runs whole");
  }
  std::uint64_t run(std::uint64_t first, std::uint64_t, Reduction& r,
                    const BatchHooks& hooks) override {
    if (first != 0) throw std::logic_error("a vegas job runs from its first iteration");
    VegasReduction& v = dynamic_cast<VegasReduction&>(r);
    RunOptions o;
    o.work_group_size = wg_;
    std::uint64_t done = 0;
    o.progress = [&](std::uint64_t d, std::uint64_t) { done = d; };
    o.after_launch = [&](std::uint64_t next, const Reducer&) {
      v.merged_ = next;
      return !hooks.launch || hooks.launch(done, job().samples);
    };
    v.outcome = run_vegas(device_, build_, o);
    if (v.outcome.complete) {
      v.merged_ = batches();
      if (hooks.launch) hooks.launch(job().samples, job().samples);
    }
    return v.merged_;
  }
  std::uint64_t work(std::uint64_t first, std::uint64_t end) const override {
    std::uint64_t n = 0;
    for (std::uint64_t it = first; it < std::min(end, batches()); ++it)
      n += job().vegas_iteration_samples(static_cast<int>(it));
    return n;
  }
  bool target_met(const Reduction&) const override { return false; }
  Result result(const Reduction& r) const override {
    const Job& j = job();
    const VegasOutcome& o = dynamic_cast<const VegasReduction&>(r).outcome;
    Result res;
    res.job = j;
    res.next_batch = r.merged();
    res.complete = o.complete;
    res.estimate = o.estimate;
    if (!o.complete) res.estimate.estimate = res.estimate.standard_error = NAN;
    res.sampler_params = sampler_params(j);
    // The warm-up as it ran (vegas_warmup_goes_on), and the averaged
    // iterations' samples after it.
    if (o.complete) {
      res.sampler_params["warmup"] = o.warmup;
      res.sampler_params["samples_per_iteration"] = o.per_iteration;
    }
    res.sampler_params["hypercubes"] = o.hypercubes.hypercubes;
    res.sampler_params["hypercubes_per_axis"] = o.hypercubes.per_axis;
    res.sampler_params["map"] = o.map;
    if (o.bins) res.sampler_params["bins"] = o.bins;
    if (o.step_axis >= 0) res.sampler_params["step_axis"] = o.step_axis;
    if (o.map_gain > 0) res.sampler_params["map_gain"] = o.map_gain;
    res.sampler_params["points"] = o.points;
    if (j.integral().vegas.points == VegasPoints::Auto && o.map_movement > 0)
      res.sampler_params["map_movement"] = o.map_movement;
    if (o.probe_samples) {
      res.sampler_params["probe_samples"] = o.probe_samples;
      res.sampler_params["net_gain"] = o.net_gain;
    }
    if (o.points == "sobol") {
      res.sampler_params["net_map"] = o.net_map;
      res.sampler_params["nets"] = o.nets.count;
      res.sampler_params["net_samples"] = o.nets.net;
      // The random iterations averaged in: those before the probe, where one ran.
      res.sampler_params["iterations"] = o.iterations.size() - o.warmup;
      if (o.iterations.size() == static_cast<std::size_t>(o.warmup))
        res.sampler_params.erase("samples_per_iteration");
    }
    res.warnings = integrate_warnings(j, o.estimate, false);
    for (const auto& d : o.doubts) res.warnings.push_back("not reliable: " + d);
    VegasSummary s;
    s.chi2_dof = o.average.chi2_dof;
    s.chi2_p = o.average.q;
    s.reliable = o.reliable;
    s.doubts = o.doubts;
    s.hypercubes = o.hypercubes.hypercubes;
    s.hypercubes_per_axis = o.hypercubes.per_axis;
    for (std::size_t i = 0; i < o.iterations.size(); ++i) {
      const auto& it = o.iterations[i];
      s.iterations.push_back({it.estimate, it.standard_error, it.samples, it.nonfinite,
                              static_cast<int>(i) >= o.warmup});
    }
    res.vegas = s;
    res.seconds = o.seconds;
    add_provenance(res);
    return res;
  }
};

}  // namespace

std::unique_ptr<PreparedJob> make_vegas_job(Device& device, IntegrateBuild build,
                                            std::size_t work_group_size) {
  return std::make_unique<VegasJob>(device, std::move(build), work_group_size);
}

}  // namespace strata
