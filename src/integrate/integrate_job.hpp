#pragma once
// The integrate kind: an integral's samples in batches on the integrate
// kernel (plain, stratified, latin, sobol; any domain and importance), and
// vegas, whose batches are its iterations (integrate/vegas_job.cpp).
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cl/device.hpp"
#include "cl/program_cache.hpp"
#include "core/kind.hpp"

namespace strata {

// Builds the job's kernel (a bad integrand throws BuildError here, before
// anything runs) and returns it as the kind that runs it.
std::unique_ptr<PreparedJob> prepare_integrate(Device& device, ProgramCache& cache, const Job& job,
                                               std::size_t work_group_size);

// Device-free, for replaying records (merge): the reduction an integral's
// batches merge into (vegas's are not replayed: this throws), whether it
// meets the job's target, and its result without provenance.
std::unique_ptr<Reduction> integrate_reduction(const Job& job);
bool integrate_target_met(const Job& job, const Reduction& r);
Result integrate_result(const Job& job, const Reduction& r);

// What the sampler made of the job's batches, for the result.
nlohmann::json sampler_params(const Job& job);

// Relative error below which a single-precision estimate is limited by
// rounding rather than by sampling (2^-20).
constexpr double kSingleResolution = 1.0 / (1 << 20);

// What to doubt about an integral's estimate: NaN/Inf samples, samples
// rounded down, a target not reached, a rejection density that does not fit,
// rounding in single precision.
std::vector<std::string> integrate_warnings(const Job& job, const Estimate& e, bool converged);

}  // namespace strata
