// Stratified batches whose sample count the grid does not divide: every
// sample lies in a cell and each cell's mean counts by its volume, so such a
// batch keeps the error of a stratified one (not of the few samples that
// used to be drawn over the whole box), within 4 sigma and with an honest
// sigma, on the same bits however the run is split.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/exact_json.hpp"
#include "integrate/integrate_job.hpp"
#include "rng/grid.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::integrate;
using test::job_from_toml;
using test::z_score;

struct Case {
  const char* name;
  int dims;
  const char* bounds;  // extra TOML lines
  const char* integrand;
  std::uint64_t batch;  // one the grid does not divide
  double exact;
};

std::string job_toml(const Case& c, const char* precision, std::uint64_t batches,
                     std::uint64_t seed) {
  std::ostringstream s;
  s << "[[job]]\nname = \"strat-" << c.name << "-" << precision << "\"\ndims = " << c.dims << "\n"
    << c.bounds << "integrand = \"\"\"\n  " << c.integrand
    << "\n\"\"\"\nsamples = " << batches * c.batch << "\nbatch = " << c.batch
    << "\nsampler = \"stratified\"\nprecision = \"" << precision << "\"\nseed = " << seed << "\n";
  return s.str();
}

const double kE = std::numbers::e;

// exp(x + y) over the unit square: smooth, with E[(df/dx)^2] = E[f^2].
const Case kExp2d = {"exp2d", 2, "", "exp(x[0] + x[1])", 4095, (kE - 1) * (kE - 1)};

const Case kCases[] = {
    kExp2d,
    {"gauss2-box", 2, "lower = -1.0\nupper = 2.0\n", "exp(-x[0] * x[0] - x[1] * x[1])", 6250,
     std::pow(std::sqrt(std::numbers::pi) / 2 * (std::erf(2.0) + std::erf(1.0)), 2)},
    {"poly3", 3, "", "x[0] + x[1] * x[1] + x[2] * x[2] * x[2]", 65535, 13.0 / 12.0},
    {"exp5", 5, "", "exp(0.5 * (x[0] + x[1] + x[2] + x[3] + x[4]))", 99999,
     std::pow(2 * (std::sqrt(kE) - 1), 5)},
    {"gauss8", 8, "",
     "real s = 0;\n  for (int i = 0; i < DIMS; ++i) { real t = 3 * (x[i] - 0.5f); s += t * t; }\n  "
     "return exp(-s);",
     50000, std::pow(std::sqrt(std::numbers::pi) / 3 * std::erf(1.5), 8)},
};

TEST(Stratified, TheCasesBatchesAreOnesTheGridDoesNotDivide) {
  for (const Case& c : kCases) EXPECT_GT(plan_grid(c.batch, c.dims).extra, 0u) << c.name;
}

// The variance of a stratified batch mean of a smooth f, to first order in
// the cell sides h_a: a cell's jittered sample has variance
// sum_a h_a^2 / 12 (df/dx_a)^2, and the batch mean (1/S^2) sum_c var_c / n_c.
// For exp(x + y) at a batch of 4095 (64 x 63 cells, 63 of them with a second
// sample) that is 1.04e-7; the 63 samples the old grid drew over the whole
// square added 63 var(f) / 4095^2 = 5.6e-6, 54 times as much.
TEST(Stratified, ABatchTheGridDoesNotDivideKeepsTheStratifiedRate) {
  const Case& c = kExp2d;
  const GridLayout L = plan_grid(c.batch, c.dims);
  ASSERT_EQ(L.radix.size(), 2u);
  ASSERT_GT(L.extra, 0u);
  const double mean_f2 = std::pow((kE * kE - 1) / 2, 2);  // E[f^2] = E[(df/dx)^2]
  double h2 = 0;
  for (auto m : L.radix) h2 += 1.0 / (static_cast<double>(m) * m);
  const double cells = static_cast<double>(L.cells);
  const double batch_var =
      h2 / 12 * mean_f2 / cells * (1 - static_cast<double>(L.extra) / (2 * cells));
  const double old_remainder = static_cast<double>(L.extra) * (mean_f2 - c.exact * c.exact) /
                               (static_cast<double>(c.batch) * c.batch);
  ASSERT_GT(old_remainder, 20 * batch_var) << "the case must tell the two apart";

  const std::uint64_t batches = 16;
  const int seeds = 32;
  double sum_e2 = 0, sum_reported = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const Estimate e = integrate(job_from_toml(job_toml(c, "double", batches, seed)));
    sum_e2 += (e.estimate - c.exact) * (e.estimate - c.exact);
    sum_reported += e.standard_error * e.standard_error;
  }
  const double predicted = batch_var / batches;
  // Over 32 seeds the mean squared error exceeds twice its expectation with
  // probability below 0.1% (chi^2 on 32 degrees of freedom).
  EXPECT_LT(sum_e2 / seeds, 2 * predicted) << "predicted " << predicted;
  EXPECT_GT(sum_e2 / seeds, 0.4 * predicted) << "predicted " << predicted;
  EXPECT_LT(sum_reported / seeds, 2 * predicted) << "predicted " << predicted;
  EXPECT_GT(sum_reported / seeds, 0.5 * predicted) << "predicted " << predicted;
}

class StratifiedRemainder : public ::testing::TestWithParam<std::tuple<int, const char*>> {};

TEST_P(StratifiedRemainder, WithinFourSigma) {
  const auto& [ci, precision] = GetParam();
  const Case& c = kCases[ci];
  const Estimate e = integrate(job_from_toml(job_toml(c, precision, 32, 7)));
  EXPECT_EQ(e.used, 32 * c.batch);
  EXPECT_GT(e.standard_error, 0);
  // Single precision rounds each sample's value, a bias the sampling error
  // does not see (as in Analytic.WithinFourSigma).
  const double floor =
      std::string(precision) == "single" ? kSingleResolution * std::abs(c.exact) : 0;
  EXPECT_LT(std::abs(e.estimate - c.exact), 4 * e.standard_error + floor)
      << c.name << ": estimate " << e.estimate << " exact " << c.exact << " stderr "
      << e.standard_error;
}

INSTANTIATE_TEST_SUITE_P(Cases, StratifiedRemainder,
                         ::testing::Combine(::testing::Range(0, 5),
                                            ::testing::Values("single", "double")),
                         [](const auto& info) {
                           std::string n = std::string(kCases[std::get<0>(info.param)].name) + "_" +
                                           std::get<1>(info.param);
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// The spread over 32 seeds matches the reported sigma (the chi^2 band of
// test::expect_honest_over_seeds), in 2-d and, in single precision, in 3-d.
// 64 batches: with 16, each z is Student's t on 15 degrees of freedom, whose
// mean z^2 over 32 seeds (expected 1.15, sd 0.33) leaves the band too often.
TEST(Stratified, HonestSigmaAtABatchTheGridDoesNotDivide) {
  test::expect_honest_over_seeds(
      [](int seed) { return job_from_toml(job_toml(kExp2d, "double", 64, seed)); }, kExp2d.exact);
  const Case& poly = kCases[2];
  Case small = poly;
  small.batch = 4000;  // 16 x 16 x 15 cells, 160 of them with a second sample
  ASSERT_GT(plan_grid(small.batch, small.dims).extra, 0u);
  test::expect_honest_over_seeds(
      [&](int seed) { return job_from_toml(job_toml(small, "single", 64, seed)); }, small.exact);
}

// The weights are a function of the sample's index alone: work-group sizes
// and batch ranges run one after another give the bits of one whole run.
TEST(Stratified, WeightedBatchesKeepTheirBitsHoweverTheRunIsSplit) {
  const Job job = job_from_toml(job_toml(kCases[4], "single", 40, 3));
  const Estimate ref = integrate(job);
  for (std::size_t wg : {1, 7, 64}) {
    const Estimate e = integrate(job, wg);
    EXPECT_EQ(double_bits(e.estimate), double_bits(ref.estimate)) << "wg " << wg;
    EXPECT_EQ(double_bits(e.standard_error), double_bits(ref.standard_error)) << "wg " << wg;
  }
  IntegrateBuild pj = prepare(test::device(), test::cache(), job);
  Reducer r;
  for (std::uint64_t cut : {std::uint64_t{3}, std::uint64_t{17}, job.batches()}) {
    RunOptions o;
    o.first_batch = r.state().count;
    o.end_batch = cut;
    r = run_integrate(test::device(), pj, o, r).reducer;
  }
  const Estimate split = r.finish(job.sampler, job.estimate_scale());
  EXPECT_EQ(double_bits(split.estimate), double_bits(ref.estimate));
  EXPECT_EQ(double_bits(split.standard_error), double_bits(ref.standard_error));
}

}  // namespace
}  // namespace strata
