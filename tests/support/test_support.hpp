#pragma once
// Shared by the device tests: one device and one program cache for the whole
// test binary (with the config helpers of config_support.hpp). A missing
// OpenCL device fails the tests; it never skips them.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "cl/device.hpp"
#include "config_support.hpp"
#include "strata/config.hpp"
#include "integrate/integrator.hpp"
#include "cl/program_cache.hpp"

namespace strata::test {

Device& device();
ProgramCache& cache();

// Builds and runs a job on the test device (vegas jobs through run_vegas);
// *lanes (if given) receives the build's lanes per work-item.
Estimate integrate(const Job& job, std::size_t work_group_size = 0, int* lanes = nullptr);
// The same, through the batch loop, for the whole result (a grid's points,
// a vector's components).
Result run_whole(const Job& job);

// |estimate - exact| in units of the reported standard error.
double z_score(const Estimate& e, double exact);

// Runs job_for(seed) for seeds 1 .. K and checks that the reported errors are
// honest: the mean of z^2 lies in [0.5, 1.6] (chi^2_K / K does with
// probability 97.5% for K = 32 and 99.8% for K = 64), and the spread of
// the estimates over the seeds is within 30% of the root mean square
// reported sigma.
// The spread is taken about the exact value's neighbourhood by Welford's
// updates, since a tiny spread of a large value cancels in sum-of-squares
// form.
// `mixed`: the seeds' runs may take different paths whose sigmas differ
// many times over (vegas's nets on some seeds, its iterations on others).
// The spread of the estimates is then that of the few runs with the larger
// sigma, too few to set against the root mean square; only the mean z^2,
// which weighs every run by its own sigma, is checked, and that no |z|
// exceeds 5.
void expect_honest_over_seeds(const std::function<Job(int seed)>& job_for, double exact,
                              int K = 32, bool mixed = false);

}  // namespace strata::test
