// Stopping at a target error: a run stops at the first batch (after the
// minimum) whose standard error meets the target, always at the same batch
// for the same config; with samples as the ceiling, it says whether it got
// there; and the intervals of stopped runs still cover.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "strata/config.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

Job target_job(const std::string& target, const char* sampler = "plain", std::uint64_t seed = 1,
               const char* samples = "1e8") {
  return test::job_from_toml(std::string("[[job]]\nname = \"target\"\ndims = 3\n") +
                             "integrand = \"exp(-x[0] * x[1] * x[2])\"\nsamples = " + samples +
                             "\nsampler = \"" + sampler + "\"\nseed = " + std::to_string(seed) +
                             "\n" + target + "\n");
}

IntegrateOutcome run_to_target(const Job& job, std::uint64_t end_batch = UINT64_MAX,
                               const Reducer& from = {}, std::uint64_t first = 0) {
  IntegrateBuild pj = prepare(test::device(), test::cache(), job);
  RunOptions o;
  o.first_batch = first;
  o.end_batch = end_batch;
  o.stop_after_batch = [&](const Reducer& r) { return target_met(job, r); };
  return run_integrate(test::device(), pj, o, from);
}

TEST(Target, StopsAtTheFirstBatchThatMeetsIt) {
  struct Case {
    const char* sampler;
    double target;  // reachable well inside the ceiling
  };
  for (const Case& c : {Case{"plain", 3e-5}, Case{"stratified", 2e-6}, Case{"sobol", 1e-8}}) {
    const char* sampler = c.sampler;
    char target[64];
    std::snprintf(target, sizeof target, "target_rel_error = %g", c.target);
    const Job job = target_job(target, sampler);
    EXPECT_EQ(job.batch, default_batch(job.samples, job.sampler, true));
    const IntegrateOutcome o = run_to_target(job);
    ASSERT_TRUE(o.stopped) << sampler;
    const std::uint64_t n = o.next_batch;
    EXPECT_GE(n, kMinTargetBatches);
    EXPECT_LT(n, job.batches()) << sampler << ": the ceiling is far off";
    EXPECT_LE(o.estimate.standard_error, c.target * std::abs(o.estimate.estimate));
    EXPECT_EQ(o.estimate.batches, n);
    // One batch fewer did not meet it.
    Reducer before;
    {
      IntegrateBuild pj = prepare(test::device(), test::cache(), job);
      RunOptions r;
      r.end_batch = n - 1;
      before = run_integrate(test::device(), pj, r).reducer;
    }
    EXPECT_FALSE(target_met(job, before)) << sampler;
  }
}

// The stopping point is a function of the batches alone: a run resumed from
// any earlier point stops on the same batch with the same bits.
TEST(Target, ResumedRunsStopOnTheSameBatch) {
  const Job job = target_job("target_rel_error = 5e-6", "stratified", 3);
  const IntegrateOutcome whole = run_to_target(job);
  ASSERT_TRUE(whole.stopped);
  const IntegrateOutcome part = run_to_target(job, whole.next_batch / 2);
  ASSERT_FALSE(part.stopped);
  const IntegrateOutcome rest = run_to_target(job, UINT64_MAX, part.reducer, part.next_batch);
  ASSERT_TRUE(rest.stopped);
  EXPECT_EQ(rest.next_batch, whole.next_batch);
  EXPECT_EQ(rest.estimate.estimate, whole.estimate.estimate);
  EXPECT_EQ(rest.estimate.standard_error, whole.estimate.standard_error);
}

TEST(Target, NeverStopsBeforeTheMinimumNumberOfBatches) {
  const IntegrateOutcome o = run_to_target(target_job("target_abs_error = 1.0"));
  EXPECT_TRUE(o.stopped);
  EXPECT_EQ(o.next_batch, kMinTargetBatches);
}

TEST(Target, AnUnreachableTargetRunsToTheCeiling) {
  const Job job = target_job("target_abs_error = 1e-12", "plain", 1, "1e6");
  const IntegrateOutcome o = run_to_target(job);
  EXPECT_FALSE(o.stopped);
  EXPECT_TRUE(o.complete);
  EXPECT_EQ(o.estimate.used, job.samples);
  EXPECT_FALSE(target_met(job, o.reducer));
}

// Stopping on the error it estimates could make a run stop on an
// under-estimate: over 40 seeds, the 95% intervals of stopped runs still
// cover the exact value at least 34 times (Bin(40, 0.95) falls below that
// with probability about 1.4%; the seeds are fixed, so the outcome is too).
TEST(Target, StoppedRunsStillCover) {
  // The exact value of the integral of exp(-xyz) over the unit cube, from
  // its series sum_k (-1)^k / (k! (k+1)^3).
  double exact = 0, fact = 1;
  for (int k = 0; k < 30; ++k) {
    if (k) fact *= k;
    exact += (k % 2 ? -1.0 : 1.0) / (fact * std::pow(k + 1.0, 3));
  }
  for (const char* sampler : {"plain", "stratified"}) {
    int covered = 0;
    for (int seed = 1; seed <= 40; ++seed) {
      const IntegrateOutcome o =
          run_to_target(target_job("target_rel_error = 1e-4", sampler, seed, "1e7"));
      EXPECT_TRUE(o.stopped);
      covered += o.estimate.ci95_lo <= exact && exact <= o.estimate.ci95_hi;
    }
    EXPECT_GE(covered, 34) << sampler;
  }
}

}  // namespace
}  // namespace strata
