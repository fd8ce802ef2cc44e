// Rejection importance sampling: candidates uniform on the domain, kept
// with probability pdf / max. Analytic integrals within 4 sigma on a box and
// on the hemisphere, zero variance when pdf has the integrand's shape,
// honest errors over seeds, the acceptance reported (and checked against
// 1 / (max * measure)), and shards that merge to the same bits, attempts and
// all.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "cli_support.hpp"
#include "strata/config.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::job_from_toml;
using test::z_score;

Job rejection_job(const std::string& body, const char* sampler, int seed,
                  std::uint64_t samples = 1 << 18) {
  std::ostringstream s;
  s << "[[job]]\nname = \"r\"\nsampler = \"" << sampler << "\"\nsamples = " << samples
    << "\nseed = " << seed << "\n"
    << body;
  return job_from_toml(s.str());
}

// int_0^1 x^2 dx with p = 2x: f / p = x / 2.
const char* kRamp =
    "dims = 1\nintegrand = \"x[0] * x[0]\"\n"
    "importance = { method = \"rejection\", pdf = \"2 * x[0]\", max = 2.0 }\n";

TEST(Rejection, WithinFourSigmaForEveryPointSet) {
  for (const char* sampler : {"plain", "stratified", "latin", "sobol"}) {
    const Estimate e = test::integrate(rejection_job(kRamp, sampler, 1));
    EXPECT_LT(std::abs(z_score(e, 1.0 / 3)), 4) << sampler << ": " << e.estimate;
    // Half the candidates are kept: 1 / (max * length).
    const double kept = static_cast<double>(e.used) / e.attempts;
    EXPECT_NEAR(kept, 0.5, 5 * std::sqrt(0.25 / e.attempts)) << sampler;
  }
}

TEST(Rejection, ZeroVarianceWhenThePdfHasTheIntegrandsShape) {
  // 8 x y over the unit square with p = 4 x y: every sample is 2.
  const Estimate e = test::integrate(rejection_job(
      "dims = 2\nintegrand = \"8 * x[0] * x[1]\"\n"
      "importance = { method = \"rejection\", pdf = \"4 * x[0] * x[1]\", max = 4.0 }\n",
      "plain", 1, 1 << 16));
  EXPECT_NEAR(e.estimate, 2.0, 1e-12);
  EXPECT_LT(e.standard_error, 1e-12);
}

TEST(Rejection, WorksOnTheHemisphere) {
  // int z^2 dw = 2 pi / 3, with p = z / pi (the cosine lobe, bounded by 1 / pi).
  const Estimate e = test::integrate(rejection_job(
      "domain = \"hemisphere\"\nintegrand = \"x[2] * x[2]\"\n"
      "importance = { method = \"rejection\", pdf = \"x[2] / M_PI\", max = 0.3183098861837907 }\n",
      "plain", 2));
  EXPECT_LT(std::abs(z_score(e, 2 * std::numbers::pi / 3)), 4) << e.estimate;
}

TEST(Rejection, ErrorIsHonestOverSeeds) {
  test::expect_honest_over_seeds(
      [](int seed) { return rejection_job(kRamp, "plain", seed, 1 << 16); }, 1.0 / 3);
}

TEST(Rejection, ConfigErrorsNameTheKey) {
  const std::string head =
      "[[job]]\nname = \"r\"\ndims = 1\nintegrand = \"x[0]\"\nsamples = 1000\n";
  auto expect = [&](const std::string& extra, const std::string& key, const std::string& words) {
    test::expect_config_issue(head + extra, key, words);
  };

  expect("importance = { method = \"rejection\", pdf = \"1\" }\n", "importance.max", "above 0");
  expect("importance = { method = \"rejection\", max = 1.0 }\n", "importance.pdf", "expression");
  expect("importance = { method = \"rejection\", pdf = \"1\", max = -1.0 }\n", "importance.max",
         "above 0");
  expect("importance = { method = \"rejection\", pdf = \"1\", max = 1.0, exponent = 2 }\n",
         "importance.exponent", "rejection");
  expect(
      "sampler = \"vegas\"\n"
      "importance = { method = \"rejection\", pdf = \"1\", max = 1.0 }\n",
      "importance", "vegas");
}

class RejectionCli : public test::Cli {};

TEST_F(RejectionCli, ReportsAcceptanceAndWarnsWhenThePdfIsWrong) {
  const auto good = write("good.toml", std::string("[[job]]\nname = \"ramp\"\nsamples = 100000\n") +
                                           kRamp + "exact = 0.3333333333333333\n");
  test::Proc r = test::run_strata("run " + good.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = test::read_json(out / "ramp.json");
  EXPECT_NEAR(j["acceptance"].get<double>(), 0.5, 0.01);
  EXPECT_GT(j["attempts"].get<std::uint64_t>(), 190000u);
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];

  // pdf = 1 over [0, 2] is not normalized (that would be 1/2).
  const auto bad = write("bad.toml", R"toml([[job]]
name = "flat"
samples = 100000
dims = 1
upper = 2.0
integrand = "x[0]"
importance = { method = "rejection", pdf = "1.0", max = 1.0 }
)toml");
  r = test::run_strata("run " + bad.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto w = test::read_json(out / "flat.json")["warnings"];
  ASSERT_EQ(w.size(), 1u) << w;
  EXPECT_NE(w[0].get<std::string>().find("not normalized"), std::string::npos) << w;
}

TEST_F(RejectionCli, ShardsMergeToTheSameBitsAndAttempts) {
  const auto cfg = write("r.toml", std::string("[[job]]\nname = \"ramp\"\nsamples = 400000\n"
                                               "batch = 25000\nsampler = \"plain\"\n") +
                                       kRamp);
  ASSERT_EQ(
      test::run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string()).status, 0);
  std::string parts;
  for (int i = 0; i < 3; ++i) {
    const auto d = dir / ("s" + std::to_string(i));
    ASSERT_EQ(test::run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) +
                               "/3 --out " + d.string())
                  .status,
              0);
    parts += (d / "ramp.json").string() + " ";
  }
  const test::Proc m = test::run_strata("merge " + parts + "--out " + (dir / "m").string());
  ASSERT_EQ(m.status, 0) << m.err;
  const auto whole = test::read_json(dir / "whole" / "ramp.json");
  const auto merged = test::read_json(dir / "m" / "ramp.json");
  EXPECT_EQ(test::numbers_of(whole), test::numbers_of(merged));
  EXPECT_EQ(whole["attempts"], merged["attempts"]);
  EXPECT_EQ(whole["acceptance"], merged["acceptance"]);
}

}  // namespace
}  // namespace strata
