#include "integrate/grid_job.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/exact_json.hpp"
#include "integrate/built_job.hpp"
#include "integrate/integrate_job.hpp"
#include "integrate/integrate_source.hpp"

namespace strata {

GridReduction::GridReduction(const Job& job, std::size_t points, std::uint64_t point_batches)
    : point_batches_(point_batches) {
  points_.assign(points, integral_tallies(job));
}

std::uint64_t GridReduction::merged() const {
  std::uint64_t n = 0;
  for (const auto& t : points_) n += t.merged();
  return n;
}

void GridReduction::add(const BatchRecord& record) { add_batch(merged(), record); }

void GridReduction::add_batch(std::uint64_t b, const BatchRecord& record) {
  if (b >= point_batches_ * points_.size())
    throw std::runtime_error("a batch record past the grid's last batch");
  points_[b / point_batches_].add(record);
}

nlohmann::json GridReduction::save() const {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& t : points_) a.push_back(t.size() == 1 ? to_json(t[0].state()) : t.save());
  return a;
}

GridReduction GridReduction::restore(const Job& job, const nlohmann::json& saved,
                                     std::size_t points, std::uint64_t point_batches) {
  if (!saved.is_array() || saved.size() != points)
    throw std::runtime_error("its reduction does not hold the grid's " + std::to_string(points) +
                             " points");
  GridReduction g(job, 0, point_batches);
  for (const auto& s : saved) {
    const bool one = job.integral().components == 1;
    g.points_.push_back(restore_integral_tallies(job, one ? nlohmann::json::array({s}) : s));
  }
  for (const auto& t : g.points_)
    if (t.merged() > point_batches)
      throw std::runtime_error("its reduction has a grid point of more batches than a point has");
  return g;
}

std::unique_ptr<Reduction> GridReduction::clone() const {
  return std::make_unique<GridReduction>(*this);
}

namespace {

std::uint64_t point_batches(const Job& job) {
  return job.integral().grid.point_samples / job.batch;
}

}  // namespace

std::unique_ptr<Reduction> grid_reduction(const Job& job) {
  return std::make_unique<GridReduction>(job, job.integral().grid.size(), point_batches(job));
}

Result grid_result(const Job& j, const Reduction& r) {
  const auto& g = dynamic_cast<const GridReduction&>(r);
  Result res;
  res.job = j;
  auto points = std::make_shared<GridEstimates>();
  Estimate& all = res.estimate;
  all.estimate = all.standard_error = all.variance = NAN;
  all.ci95_lo = all.ci95_hi = all.ci95_factor = NAN;
  for (std::size_t p = 0; p < g.size(); ++p) {
    Estimate e = g[p][0].finish(j.sampler, j.estimate_scale());
    if (g[p].size() > 1) {
      // The point's estimates are its components'; its counts stay.
      points->components.push_back(*component_estimates(j, g[p]));
      e.estimate = e.standard_error = e.variance = e.ci95_lo = e.ci95_hi = NAN;
    }
    all.used += e.used;
    all.nonfinite += e.nonfinite;
    all.batches += e.batches;
    all.attempts += e.attempts;
    points->points.push_back(e);
  }
  // With a target, a point is done when it meets it or reaches its ceiling.
  const std::uint64_t per = point_batches(j);
  std::size_t done = 0, met = 0;
  for (std::size_t p = 0; p < g.size(); ++p) {
    const bool m = tallies_target_met(j, g[p]);
    if (j.has_target()) points->converged.push_back(m);
    met += m;
    done += m || g[p].merged() >= per;
  }
  res.grid = points;
  res.next_batch = g.merged();
  res.complete = done == g.size();
  res.converged = j.has_target() && met == g.size();
  res.sampler_params = sampler_params(j);
  // The warnings of a whole job, over the grid's samples (NaN or Inf ones,
  // rounding); a target's, over its points.
  res.warnings = integrate_warnings(j, all, true);
  if (j.has_target() && met < g.size())
    res.warnings.push_back(std::to_string(g.size() - met) + " of the grid's " +
                           std::to_string(g.size()) +
                           " points did not reach the target error within " +
                           std::to_string(j.integral().grid.point_samples) +
                           " samples (their converged is false); raise samples (the ceiling of "
                           "each point) or loosen the target");
  return res;
}

namespace {

class GridJob : public BuiltJob {
 public:
  using BuiltJob::BuiltJob;
  std::uint64_t batches() const override { return job().batches(); }
  // A target is each point's: the job stops when every point has met it.
  Capabilities can() const override { return {true, true, true}; }
  std::string describe() const override {
    const Job& j = job();
    return "a grid of " + std::to_string(points()) + " points of " +
           std::to_string(j.integral().grid.point_samples) + " samples in " +
           std::to_string(point_batches(j)) + " batches" +
           (j.integral().grid.common_random_numbers ? ", common random numbers" : "") +
           build_words();
  }
  void warm_up() override {
    strata::warm_up(device_, build_, wg_);
    info_.seconds = build_.build_seconds;
  }
  std::unique_ptr<PreparedJob> rebind(const Job& j) const override {
    return std::make_unique<GridJob>(device_, rebuilt_for(j), wg_);
  }
  std::string refusal(const Job& j) const override {
    if (!is_replicated(j.sampler) || point_batches(j) >= 2) return "";
    return "at " + std::to_string(j.integral().grid.point_samples) +
           " samples a point it has fewer than 2 batches of " +
           std::to_string(j.batch) + ", which a " + to_string(j.sampler) +
           " job needs to estimate its error; lower batch or raise the sample count";
  }
  std::unique_ptr<Reduction> start() const override { return grid_reduction(job()); }
  std::unique_ptr<Reduction> restore(const nlohmann::json& saved) const override {
    return std::make_unique<GridReduction>(
        GridReduction::restore(job(), saved, points(), point_batches(job())));
  }
  std::uint64_t run(std::uint64_t first, std::uint64_t end, Reduction& r,
                    const BatchHooks& hooks) override {
    GridReduction& g = dynamic_cast<GridReduction&>(r);
    // Each batch into its point's tally, as it merges (the integrator's own
    // reducer, of every point's batches at once, is not the result).
    Reducer all;
    auto merge = [&](std::uint64_t b, const BatchRecord& rec) { g.add_batch(b, rec); };
    if (!job().has_target()) return run_kernel(first, end, all, g, hooks, merge);
    // With a target, point by point: each runs until it meets its target
    // (checked after every batch, so where it stops depends on its batches
    // alone) or its ceiling, and a point already met is passed over.
    const std::uint64_t per = point_batches(job());
    end = std::min(end, batches());
    std::uint64_t b = first, before = 0;
    while (b < end) {
      const std::uint64_t p = b / per, point_end = std::min(end, (p + 1) * per);
      if (tallies_target_met(job(), g[p])) {
        b = (p + 1) * per;
        continue;
      }
      bool stop = false;
      BatchHooks h;
      h.batch = [&](std::uint64_t bb, const BatchRecord& rec, const Reduction& red) {
        // A stop asked for stays asked for: batches of launches in flight
        // after it still merge, and may meet the point's target.
        stop = (hooks.batch && hooks.batch(bb, rec, red)) || stop;
        return stop || tallies_target_met(job(), g[p]);
      };
      h.launch = [&](std::uint64_t d, std::uint64_t total) {
        stop = (hooks.launch && !hooks.launch(before + d, total)) || stop;
        return !stop;
      };
      const std::uint64_t next = run_kernel(b, point_end, all, g, h, merge);
      before += (next - b) * job().batch;  // the samples of the batches merged
      if (stop) return next;
      b = tallies_target_met(job(), g[p]) ? (p + 1) * per : next;
    }
    return end;
  }
  std::uint64_t work(std::uint64_t first, std::uint64_t end) const override {
    end = std::min(end, batches());
    return first < end ? (end - first) * job().batch : 0;
  }
  bool target_met(const Reduction& r) const override {
    // From the last point, which runs last: one point's check while the
    // grid runs, however many points it has.
    const auto& g = dynamic_cast<const GridReduction&>(r);
    for (std::size_t p = g.size(); p-- > 0;)
      if (!tallies_target_met(job(), g[p])) return false;
    return job().has_target();
  }
  Result result(const Reduction& r) const override {
    Result res = grid_result(job(), r);
    add_provenance(res);
    return res;
  }

 private:
  std::size_t points() const { return job().integral().grid.size(); }
};

}  // namespace

std::unique_ptr<PreparedJob> make_grid_job(Device& device, IntegrateBuild build,
                                           std::size_t work_group_size) {
  // Every point's row of reals is one global buffer of the kernel.
  const Job& job = build.job;
  const std::uint64_t row = reals_per_point(job) *
                            (job.integral().precision == Precision::Single ? 4 : 8);
  const std::uint64_t most = device.info().max_alloc_bytes;
  if (most > 0 && row * job.integral().grid.size() > most)
    throw std::runtime_error(
        "the grid's " + std::to_string(job.integral().grid.size()) + " points need " +
        std::to_string(row * job.integral().grid.size()) +
        " bytes of parameters, more than one buffer of the device holds (" +
        std::to_string(most) + " bytes): split the grid into jobs of at most " +
        std::to_string(most / row) + " points");
  return std::make_unique<GridJob>(device, std::move(build), work_group_size);
}

}  // namespace strata
