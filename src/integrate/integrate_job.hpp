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
#include "core/tallies.hpp"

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

// One integral's tallies (a grid's point's): one Reducer, or one per
// component, with their co-moments when the job asks for the covariance;
// and the same restored from a saved state (throws std::runtime_error on
// another shape).
Tallies integral_tallies(const Job& job);
Tallies restore_integral_tallies(const Job& job, const nlohmann::json& saved);
// Whether one integral's tallies meet the job's target (every component
// its own; false without a target).
bool tallies_target_met(const Job& job, const Tallies& t);
// A vector-valued integral's estimates, and their covariance when asked:
// its diagonal the squared standard errors, the pairs' from the co-moments
// of the same spread the errors come from (samples for plain, batch means
// for the others) over the same degrees of freedom, divided by the samples.
std::shared_ptr<const ComponentEstimates> component_estimates(const Job& job, const Tallies& t);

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
