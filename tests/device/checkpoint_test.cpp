// Batch ranges run one after another, or a run stopped after a launch and
// resumed, give the bits of one whole run: what checkpoints rest on.
#include <gtest/gtest.h>

#include "core/exact_json.hpp"
#include "test_support.hpp"

namespace {

using namespace strata;

void expect_same_bits(const Estimate& a, const Estimate& b) {
  EXPECT_EQ(double_bits(a.estimate), double_bits(b.estimate));
  EXPECT_EQ(double_bits(a.standard_error), double_bits(b.standard_error));
  EXPECT_EQ(double_bits(a.variance), double_bits(b.variance));
  EXPECT_EQ(a.used, b.used);
  EXPECT_EQ(a.batches, b.batches);
}

class Resume : public ::testing::TestWithParam<const char*> {};

// Batch ranges run one after another from the reducer so far give the bits
// of one whole run: the property checkpoints, shards and sweeps rest on.
TEST_P(Resume, SplitRangesGiveTheBitsOfOneRun) {
  Job job = test::job_from_toml(std::string("[[job]]\nname = \"split\"\ndims = 3\n") +
                                "integrand = \"x[0] * exp(x[1]) + x[2]\"\nsamples = 1003001\n"
                                "batch = 20000\nsampler = \"" +
                                GetParam() + "\"\n");
  IntegrateBuild pj = prepare(test::device(), test::cache(), job);
  const IntegrateOutcome whole = run_integrate(test::device(), pj, {});
  ASSERT_TRUE(whole.complete);
  Reducer r;
  // The last cut repeats: an empty range at the end (a checkpoint saved after
  // the last batch) must merge nothing, a short last batch included.
  for (std::uint64_t cut : {std::uint64_t{0}, std::uint64_t{7}, std::uint64_t{8}, std::uint64_t{31},
                            job.batches() - 1, job.batches(), job.batches()}) {
    RunOptions o;
    o.first_batch = r.state().count;
    o.end_batch = cut;
    r = run_integrate(test::device(), pj, o, r).reducer;
    EXPECT_EQ(r.state().count, cut);
  }
  expect_same_bits(r.finish(job.sampler, job.estimate_scale()), whole.estimate);
}

// Stopping from after_launch leaves a reducer and a position that resume
// (152 or 153 batches of 2^20, in launches sized in seconds, which may end
// inside a batch: the stop comes after the launch that completes batch 3).
TEST_P(Resume, StoppingAfterALaunchResumes) {
  Job job = test::job_from_toml(std::string("[[job]]\nname = \"stop\"\ndims = 2\n") +
                                "integrand = \"x[0] * x[1]\"\nsamples = 1.6e8\n"
                                "sampler = \"" +
                                GetParam() + "\"\n");
  IntegrateBuild pj = prepare(test::device(), test::cache(), job);
  const IntegrateOutcome whole = run_integrate(test::device(), pj, {});
  RunOptions stop;
  stop.after_launch = [&](std::uint64_t next, const Reducer&) { return next < 3; };
  const IntegrateOutcome part = run_integrate(test::device(), pj, stop);
  ASSERT_FALSE(part.complete);
  EXPECT_GT(part.next_batch, 0u);
  EXPECT_LT(part.next_batch, job.batches());
  EXPECT_EQ(part.reducer.state().count, part.next_batch);
  RunOptions rest;
  rest.first_batch = part.next_batch;
  const IntegrateOutcome done = run_integrate(test::device(), pj, rest, part.reducer);
  ASSERT_TRUE(done.complete);
  expect_same_bits(done.estimate, whole.estimate);
}

INSTANTIATE_TEST_SUITE_P(Samplers, Resume,
                         ::testing::Values("plain", "stratified", "latin", "sobol"));

}  // namespace
