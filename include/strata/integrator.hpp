#pragma once
// Runs integrate jobs. prepare() builds the job's kernel (through the program
// cache) and is where a bad integrand is found, before anything runs; run()
// splits the samples into batches, launches them, and reduces.
#include <cstdint>
#include <functional>
#include <string>

#include "strata/device.hpp"
#include "strata/job.hpp"
#include "strata/program_cache.hpp"
#include "strata/reducer.hpp"

namespace strata {

struct PreparedJob {
  Job job;
  cl::Program program;
  int width = 1;  // lanes per work-item: 1 scalar, 8 or 16 vector
  double build_seconds = 0;
  // Where the program came from: "compiled", "disk" or "memory".
  std::string cache = "compiled";
};

// Tries the vector build first and falls back to scalar work-items when the
// integrand does not compile with `real` as a vector type (a branch on x,
// say). Throws BuildError with the scalar build's log if neither compiles.
PreparedJob prepare(Device& device, ProgramCache& cache, const Job& job);

// Launches the job's kernel once with no work, so that a driver that compiles
// per work-group size (PoCL) does so now and not inside the sampling time.
// Adds its time to build_seconds.
void warm_up(Device& device, PreparedJob& job, std::size_t work_group_size = 0);

struct RunOptions {
  // 0: strata's default (32 on CPU devices, else the driver's choice). The
  // result does not depend on it.
  std::size_t work_group_size = 0;
  // Called after each launch with samples done so far.
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;
};

struct IntegrateOutcome {
  Estimate estimate;
  double seconds = 0;  // wall time of sampling and reduction
};

IntegrateOutcome run_integrate(Device& device, const PreparedJob& job, const RunOptions& opts);

}  // namespace strata
