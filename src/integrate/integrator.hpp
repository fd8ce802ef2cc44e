#pragma once
// Runs integrate jobs. prepare() builds the job's kernel (through the program
// cache) and is where a bad integrand is found, before anything runs; run()
// splits the samples into batches, launches them, and reduces.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "cl/device.hpp"
#include "cl/program_cache.hpp"
#include "core/record.hpp"
#include "core/reducer.hpp"
#include "strata/job.hpp"

namespace strata {

struct IntegrateBuild {
  Job job;
  cl::Program program;
  int width = 1;  // lanes per work-item: 1 scalar, 8 or 16 vector
  double build_seconds = 0;
  // Where the program came from: "compiled", "disk" or "memory".
  std::string cache = "compiled";
  // tabulated importance: the pilot's program (the job as a vegas one
  // without importance), and the map its pilot made in warm_up(), a
  // function of the resolved job less its samples.
  std::shared_ptr<IntegrateBuild> pilot;
  std::vector<double> table;
  double pilot_seconds = 0;
  // vegas on the box whose points are not "random" (VegasPoints), of any
  // sample count: the program that draws its Sobol' nets, the job as a
  // sobol one with its map as a tabulated density (vegas_nets_job).
  std::shared_ptr<IntegrateBuild> nets;
};

// Tries the vector build first and falls back to scalar work-items when the
// integrand does not compile with `real` as a vector type (a branch on x,
// say). Throws BuildError with the scalar build's log if neither compiles.
IntegrateBuild prepare(Device& device, ProgramCache& cache, const Job& job);

// Launches the job's kernel once with no work, so that a driver that compiles
// per work-group size (PoCL) does so now and not inside the sampling time,
// and runs a tabulated job's pilot. Adds the launch's time to build_seconds.
void warm_up(Device& device, IntegrateBuild& job, std::size_t work_group_size = 0);

struct RunOptions {
  // 0: strata's default (32 on CPU devices, else the driver's choice). The
  // result does not depend on it.
  std::size_t work_group_size = 0;
  // The batches to run, [first_batch, end_batch) of the job's batches()
  // (end_batch is clamped to it). The last batch holds the remainder when
  // samples is not a multiple of batch.
  std::uint64_t first_batch = 0;
  std::uint64_t end_batch = UINT64_MAX;
  // Called after each launch with samples done so far out of the range's.
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;
  // Called after each launch is merged, with the next batch to run and the
  // reducer so far (a launch sized in seconds may end inside a batch, so
  // the next batch may not have moved). Returning false stops the run
  // there: the batches that launches already in flight finish are merged,
  // one they leave unfinished is not, and the outcome says where it stopped.
  std::function<bool(std::uint64_t next_batch, const Reducer& reducer)> after_launch;
  // Called for every batch, in order, with what it contributed (one tally
  // per component; `reducer` merges the first).
  std::function<void(std::uint64_t batch, const BatchRecord&)> on_batch;
  // Called after each batch is merged, in batch order; true ends the run
  // there: later batches, even those already computed, are not merged. So
  // where a run stops depends on the batches alone, never on how they were
  // grouped into launches, resumed or split.
  std::function<bool(const Reducer& reducer)> stop_after_batch;
};

// The stopping rule of a job with a target error: at least
// kMinTargetBatches batches, then stderr <= max(target_abs,
// target_rel * |estimate|).
bool target_met(const Job& job, const Reducer& reducer);

// The job's bounds and parameters as kernel buffers, in the precision its
// kernel reads them (see job_data).
struct DataBuffers {
  cl::Buffer reals, ints;
};
DataBuffers upload_job_data(Device& device, const Job& job);
// A read-only buffer of `values` in the precision a job's kernel reads its
// reals in (float or double).
cl::Buffer upload_reals(Device& device, Precision precision, const std::vector<double>& values);
// The work-group size to launch with: `requested`, or strata's default for
// the device when it is 0.
std::size_t work_group_size(const Device& device, std::size_t requested);
// The same for kernels/integrate/vegas.cl.
std::size_t vegas_work_group_size(const Device& device, std::size_t requested);

struct IntegrateOutcome {
  Estimate estimate;
  Reducer reducer;               // the merged state, to resume from
  std::uint64_t next_batch = 0;  // the first batch not merged
  bool complete = false;         // reached end_batch, or stopped by stop_after_batch
  bool stopped = false;          // stopped by stop_after_batch
  double seconds = 0;            // wall time of sampling and reduction
};

// Runs the job's batches in opts' range, merging them in batch order into
// `start` (a fresh reducer, or a checkpoint's). The bits of the outcome do
// not depend on how the range is split into calls.
IntegrateOutcome run_integrate(Device& device, const IntegrateBuild& job, const RunOptions& opts,
                               const Reducer& start = {});
// The same, merging into `reducer` in place (outcome.reducer is a copy).
IntegrateOutcome run_integrate(Device& device, const IntegrateBuild& job, const RunOptions& opts,
                               Reducer& reducer);

}  // namespace strata
