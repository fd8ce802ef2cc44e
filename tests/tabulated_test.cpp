// Tabulated importance sampling: a pilot run's histogram of |f| per axis,
// mixed with a little of the uniform density and sampled by inverse CDF.
// The density on the host; on the device, analytic integrals within 4 sigma
// with every point set, zero variance when the density has the integrand's
// shape, honest errors, the gain on a product peak, and shards that merge
// to the same bits (each shard runs the same pilot).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "cli_support.hpp"
#include "strata/config.hpp"
#include "integrate/vegas.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::job_from_toml;
using test::z_score;

TEST(TabulatedMap, CutsTheHistogramAtItsQuantiles) {
  // Weight 3 on [0, 1/4), 1 on the rest: half the mass each side of 1/4.
  const VegasMap m = tabulated_map(1, 4, {3, 1, 1, 1}, 0.0);
  EXPECT_NEAR(m.edge(0, 1), 0.125, 1e-15);
  EXPECT_NEAR(m.edge(0, 2), 0.25, 1e-15);
  EXPECT_NEAR(m.edge(0, 3), 0.625, 1e-15);
  // The floor mixes in the uniform density; an empty axis stays uniform.
  const VegasMap f = tabulated_map(2, 4, {1, 0, 0, 0, 0, 0, 0, 0}, 0.2);
  // Mass (0.8 + 0.05, 0.05, 0.05, 0.05): the first quarter holds 0.85.
  EXPECT_NEAR(f.edge(0, 1), 0.25 * 0.25 / 0.85, 1e-15);
  EXPECT_GT(f.edge(0, 3) - f.edge(0, 2), 0);  // nothing collapses
  for (int i = 0; i <= 4; ++i) EXPECT_DOUBLE_EQ(f.edge(1, i), i / 4.0);
}

// A separable product peak in 4-d, exact prod c (atan(c (1 - w)) + atan(c w)).
const char* kPeak =
    "dims = 4\nintegrand = \"real p = 1; for (int i = 0; i < DIMS; ++i) { real t = x[i] - 0.3; "
    "p *= 1 / (0.01 + t * t); } return p;\"\n";
double peak_exact() { return std::pow(10 * (std::atan(7.0) + std::atan(3.0)), 4); }

Job tabulated_job(const std::string& body, const char* sampler, int seed,
                  std::uint64_t samples = 1 << 20, const char* importance = "") {
  std::ostringstream s;
  s << "[[job]]\nname = \"t\"\nsampler = \"" << sampler << "\"\nsamples = " << samples
    << "\nseed = " << seed << "\nimportance = { method = \"tabulated\"" << importance << " }\n"
    << body;
  return job_from_toml(s.str());
}

TEST(Tabulated, WithinFourSigmaForEveryPointSetAndTenfoldBelowPlain) {
  Job plain = job_from_toml(std::string("[[job]]\nname = \"t\"\nsampler = \"plain\"\nsamples = ") +
                            std::to_string(1 << 20) + "\n" + kPeak);
  const Estimate p = test::integrate(plain);
  for (const char* sampler : {"plain", "stratified", "latin", "sobol"}) {
    const Estimate e = test::integrate(tabulated_job(kPeak, sampler, 1));
    EXPECT_LT(std::abs(z_score(e, peak_exact())), 4) << sampler << ": " << e.estimate;
    EXPECT_LT(e.standard_error * 10, p.standard_error) << sampler;
  }
}

TEST(Tabulated, ZeroVarianceWhenTheDensityHasTheIntegrandsShape) {
  // A step aligned with the 4 pilot intervals, no floor: f / p = 1.5.
  const Estimate e =
      test::integrate(tabulated_job("dims = 1\nintegrand = \"x[0] < 0.25 ? (real)3 : (real)1\"\n",
                                    "plain", 1, 1 << 16, ", bins = 4, floor = 0.0, pilot = 1024"));
  EXPECT_NEAR(e.estimate, 1.5, 1e-12);
  EXPECT_LT(e.standard_error, 1e-12);
}

TEST(Tabulated, ErrorIsHonestOverSeeds) {
  test::expect_honest_over_seeds(
      [](int seed) { return tabulated_job(kPeak, "plain", seed, 1 << 16); }, peak_exact());
}

TEST(Tabulated, ConfigErrorsNameTheKey) {
  const std::string head = "[[job]]\nname = \"t\"\ndims = 1\nintegrand = \"x[0]\"\nsamples = 1e5\n";
  auto expect = [&](const std::string& extra, const std::string& key, const std::string& words) {
    test::expect_config_issue(head + extra, key, words);
  };

  expect("importance = { method = \"tabulated\", bins = 1 }\n", "importance.bins", "from 2");
  expect("importance = { method = \"tabulated\", floor = 1.5 }\n", "importance.floor", "0 to 1");
  expect("importance = { method = \"tabulated\", pilot = 10 }\n", "importance.pilot", "from 64");
  expect("importance = { method = \"tabulated\", pdf = \"1\" }\n", "importance.pdf", "tabulated");
  expect("domain = \"sphere\"\nimportance = { method = \"tabulated\" }\n", "importance.method",
         "box");
  expect("sampler = \"vegas\"\nimportance = { method = \"tabulated\" }\n", "importance", "vegas");
  // The default pilot: a tenth of the samples, at least 2^14.
  std::vector<ConfigIssue> issues;
  auto jobs =
      parse_config(head + "importance = { method = \"tabulated\" }\n", "t.toml", {}, issues);
  ASSERT_TRUE(issues.empty());
  EXPECT_EQ(jobs[0].importance.pilot, 16384u);
  EXPECT_EQ(jobs[0].importance.bins, 64);
}

class TabulatedCli : public test::Cli {};

// (On a box that is not the unit cube, so that a merge which lost the
// importance method would scale the estimate by the box's volume.)
TEST_F(TabulatedCli, ShardsMergeToTheSameBits) {
  const auto cfg = write("t.toml", std::string("[[job]]\nname = \"t\"\nsamples = 400000\n"
                                               "batch = 25000\nsampler = \"stratified\"\n"
                                               "upper = [1.0, 1.0, 1.0, 2.0]\n"
                                               "importance = { method = \"tabulated\" }\n") +
                                       kPeak);
  ASSERT_EQ(
      test::run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string()).status, 0);
  std::string parts;
  for (int i = 0; i < 2; ++i) {
    const auto d = dir / ("s" + std::to_string(i));
    ASSERT_EQ(test::run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) +
                               "/2 --out " + d.string())
                  .status,
              0);
    parts += (d / "t.json").string() + " ";
  }
  const test::Proc m = test::run_strata("merge " + parts + "--out " + (dir / "m").string());
  ASSERT_EQ(m.status, 0) << m.err;
  const auto whole = test::read_json(dir / "whole" / "t.json");
  EXPECT_EQ(test::numbers_of(whole), test::numbers_of(test::read_json(dir / "m" / "t.json")));
  EXPECT_EQ(whole["pilot_samples"], 40000);  // a tenth of the samples
}

}  // namespace
}  // namespace strata
