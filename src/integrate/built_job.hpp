#pragma once
// What the integrate kind's prepared jobs (batches of samples, and vegas)
// share: the device, the built program and the job it was built for, the
// work-group size, and how the build came about.
#include <functional>
#include <stdexcept>
#include <string>

#include "cl/device.hpp"
#include "cl/kernel_source.hpp"
#include "integrate/integrate_source.hpp"
#include "core/kind.hpp"
#include "integrate/integrator.hpp"

namespace strata {

class BuiltJob : public PreparedJob {
 public:
  BuiltJob(Device& device, IntegrateBuild build, std::size_t wg)
      : device_(device), build_(std::move(build)), wg_(wg) {
    info_ = {build_.build_seconds, build_.width, build_.cache};
  }
  const Job& job() const override { return build_.job; }
  const BuildInfo& build() const override { return info_; }

 protected:
  // The build for `j`, which must need no program of its own.
  IntegrateBuild rebuilt_for(const Job& j) const {
    if (integrate_source(j, build_.width) != integrate_source(job(), build_.width))
      throw std::logic_error("job '" + j.name + "' needs a program of its own");
    IntegrateBuild b = build_;
    b.job = j;
    return b;
  }
  // ", stratified, double, 8 lanes": the tail of describe().
  std::string build_words() const {
    return std::string(", ") + to_string(job().sampler) + ", " +
           to_string(job().integral().precision) + ", " +
           (build_.width > 1 ? std::to_string(build_.width) + " lanes" : "scalar");
  }
  // Runs batches [first, end) of the integrate kernel, merging them into
  // `reducer`, and gives each batch's record to `merged` (when set) as it
  // merges, then to hooks.batch with `r`, the kind's reduction; hooks.launch
  // after each launch. Returns the first batch not merged.
  std::uint64_t run_kernel(std::uint64_t first, std::uint64_t end, Reducer& reducer,
                           const Reduction& r, const BatchHooks& hooks,
                           const std::function<void(std::uint64_t, const BatchRecord&)>& merged =
                               nullptr) {
    RunOptions o;
    o.work_group_size = wg_;
    o.first_batch = first;
    o.end_batch = end;
    BatchRecord last;
    std::uint64_t last_batch = 0, done = 0, total = 0;
    o.on_batch = [&](std::uint64_t b, const BatchRecord& rec) {
      last = rec;
      last_batch = b;
      if (merged) merged(b, rec);
    };
    if (hooks.batch)
      o.stop_after_batch = [&](const Reducer&) { return hooks.batch(last_batch, last, r); };
    o.progress = [&](std::uint64_t d, std::uint64_t tot) {
      done = d;
      total = tot;
    };
    if (hooks.launch)
      o.after_launch = [&](std::uint64_t, const Reducer&) { return hooks.launch(done, total); };
    return run_integrate(device_, build_, o, reducer).next_batch;
  }
  // A result's provenance: the build and the device.
  void add_provenance(Result& r) const {
    r.build_seconds = info_.seconds;
    r.lanes = info_.lanes;
    r.cache = info_.cache;
    r.device = device_.info().name;
  }

  Device& device_;
  IntegrateBuild build_;
  std::size_t wg_;
  BuildInfo info_;
};

}  // namespace strata
