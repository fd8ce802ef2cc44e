#pragma once
// The sweep of a job of many values: a vector-valued integral's components,
// a grid's points (and their components). Each value has its own error
// against N; the files hold every value at every point, and the fit and
// plot that sum a sampler up are of the median error over the values,
// with the range of the values' own slopes beside it.
//
// <name>.sweep.csv: a row per sampler and N (a grid's: per sampler, N and
// grid point, its parameters under their names), with estimate[k],
// stderr[k] (and error[k] where exact is given) for each component, or
// estimate, stderr for a grid of scalar integrals. <name>.sweep.json: the
// same with intervals, and per sampler the median's fit and each value's.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "run/sweep.hpp"
#include "strata/job.hpp"

namespace strata {

// Whether a job's sweep is of many values (components or a grid).
bool sweeps_many_values(const Job& job);

// The samples a sweep's point is labelled with: each grid point's for a
// grid, the job's otherwise.
std::uint64_t sweep_samples_of(const Job& job);

WrittenSweep write_values_sweep(const std::filesystem::path& out_dir, const Plan& plan,
                                const std::vector<Point>& pts, const std::string& device);

}  // namespace strata
