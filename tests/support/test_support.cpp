#include "test_support.hpp"

#include <cmath>
#include <cstdlib>

#include "core/moments.hpp"
#include "run/batch_loop.hpp"
#include "run/kinds.hpp"

namespace strata::test {

Device& device() {
  static Device d = [] {
    try {
      return Device::open(std::getenv("STRATA_TEST_DEVICE") ? std::getenv("STRATA_TEST_DEVICE")
                                                            : "");
    } catch (const std::exception& e) {
      // No device is a failure: CI has PoCL, and skipping would hide it.
      std::fprintf(stderr, "FATAL: no OpenCL device for the tests: %s\n", e.what());
      std::abort();
    }
  }();
  return d;
}

ProgramCache& cache() {
  static ProgramCache c{ProgramCache::default_dir()};
  return c;
}

Estimate integrate(const Job& job, std::size_t work_group_size, int* lanes) {
  auto p = prepare_job(device(), cache(), job, work_group_size);
  if (lanes) *lanes = p->build().lanes;
  p->warm_up();
  return run_batches(*p, {}).result.estimate;
}

Result run_whole(const Job& job) {
  auto p = prepare_job(device(), cache(), job);
  p->warm_up();
  return run_batches(*p, {}).result;
}

void expect_honest_over_seeds(const std::function<Job(int seed)>& job_for, double exact, int K,
                              bool mixed) {
  double sum_z2 = 0, sum_var = 0;
  Moments spread;
  for (int seed = 1; seed <= K; ++seed) {
    const Estimate e = integrate(job_for(seed));
    const double z = (e.estimate - exact) / e.standard_error;
    if (mixed) EXPECT_LT(std::abs(z), 5) << "seed " << seed;
    sum_z2 += z * z;
    sum_var += e.standard_error * e.standard_error;
    spread.add(e.estimate - exact);
  }
  EXPECT_GT(sum_z2 / K, 0.5) << "reported sigma too large";
  EXPECT_LT(sum_z2 / K, 1.6) << "reported sigma too small";
  if (mixed) return;
  // Against the root mean square sigma: a variance estimate is unbiased,
  // its root is not, and where it is skewed (the spread of a few scrambled
  // nets' means) the mean sigma falls well below the spread it estimates.
  const double ratio = std::sqrt(spread.variance() / (sum_var / K));
  EXPECT_GT(ratio, 0.7) << "reported sigma too large";
  EXPECT_LT(ratio, 1.3) << "reported sigma too small";
}

double z_score(const Estimate& e, double exact) {
  return std::abs(e.estimate - exact) / e.standard_error;
}

}  // namespace strata::test
