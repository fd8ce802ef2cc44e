// Vector-valued integrands (Integral::components): every component within
// 4 sigma of its closed form under every sampler, domain warp and
// importance; honest errors per component and an honest covariance (the
// differences of components, whose errors the covariance sets, have mean
// z^2 near 1 over seeds); a component is the bits of its own scalar job;
// split and resumed runs give the bits of one; an unwritten component is
// counted NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/exact_json.hpp"
#include "run/kinds.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

// x0^k (1 + x1) over the unit square, k = 0 .. 3, and x0 x1: the first
// four are strongly correlated with one another.
const char* kPowers = R"toml(integrand = ["1 + x[1]", "x[0] * (1 + x[1])", "x[0] * x[0] * (1 + x[1])",
             "x[0] * x[0] * x[0] * (1 + x[1])", "x[0] * x[1]"]
)toml";
const double kPowersExact[] = {1.5, 0.75, 0.5, 0.375, 0.25};

Job components_job(const std::string& sampler, int seed, std::uint64_t samples,
                   const std::string& body = kPowers, const std::string& extra = "") {
  std::ostringstream s;
  s << "[[job]]\nname = \"c\"\ndims = 2\n"
    << body << "samples = " << samples << "\nsampler = \"" << sampler << "\"\nseed = " << seed
    << "\n"
    << extra;
  return test::job_from_toml(s.str());
}

void run_range(PreparedJob& pj, Reduction& r, std::uint64_t first, std::uint64_t end) {
  const std::uint64_t next = pj.run(first, end, r, {});
  ASSERT_EQ(next, std::min(end, pj.batches()));
}

// The whole run: a vector's components, or a grid's points of them.
Result run_components(const Job& job) {
  Result res = test::run_whole(job);
  EXPECT_TRUE(res.complete);
  EXPECT_TRUE(job.integral().grid.empty() ? res.components != nullptr : res.grid != nullptr);
  return res;
}

// |estimate - exact| < 4 sigma, or equal to rounding where the sampler
// integrates the component exactly (sigma 0: a constant f / p, a net on a
// linear f).
::testing::AssertionResult within_4_sigma(const Estimate& e, double exact) {
  const double miss = std::abs(e.estimate - exact);
  if (miss < 4 * e.standard_error || miss <= 1e-12 * std::abs(exact))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << e.estimate << " +- " << e.standard_error << " vs "
                                       << exact;
}

void expect_same_bits(const Estimate& a, const Estimate& b, const std::string& what) {
  EXPECT_EQ(double_bits(a.estimate), double_bits(b.estimate)) << what;
  EXPECT_EQ(double_bits(a.standard_error), double_bits(b.standard_error)) << what;
  EXPECT_EQ(a.used, b.used) << what;
}

TEST(Components, EveryComponentIsWithinFourSigmaUnderEverySampler) {
  for (const char* sampler : {"plain", "stratified", "latin", "sobol"}) {
    const Result res = run_components(components_job(sampler, 1, 1 << 18));
    ASSERT_EQ(res.components->components.size(), 5u);
    for (std::size_t k = 0; k < 5; ++k) {
      const Estimate& e = res.components->components[k];
      EXPECT_EQ(e.used, 1u << 18) << sampler << " component " << k;
      EXPECT_TRUE(within_4_sigma(e, kPowersExact[k])) << sampler << " component " << k;
    }
    EXPECT_TRUE(std::isnan(res.estimate.estimate));
    EXPECT_EQ(res.estimate.used, 1u << 18);
  }
}

TEST(Components, ImportanceAndDomainsApplyToEveryComponentAlike) {
  // The hemisphere with cosine importance: int z dw = pi, int z^2 dw =
  // int x^2 dw = 2 pi / 3.
  {
    const Job job = test::job_from_toml(
        "[[job]]\nname = \"h\"\ndomain = \"hemisphere\"\nimportance = { method = \"cosine\" }\n"
        "integrand = [\"x[2]\", \"x[2] * x[2]\", \"x[0] * x[0]\"]\nsamples = 262144\n");
    const Result res = run_components(job);
    const double exact[] = {M_PI, 2 * M_PI / 3, 2 * M_PI / 3};
    for (std::size_t k = 0; k < 3; ++k)
      EXPECT_TRUE(within_4_sigma(res.components->components[k], exact[k])) << "component " << k;
  }
  // Rejection from the density 2 x on [0, 1]: int x = 1/2, int x^2 = 1/3.
  {
    const Job job = test::job_from_toml(
        "[[job]]\nname = \"r\"\ndims = 1\n"
        "importance = { method = \"rejection\", pdf = \"2 * x[0]\", max = 2.0 }\n"
        "integrand = [\"x[0]\", \"x[0] * x[0]\"]\nsamples = 262144\n");
    const Result res = run_components(job);
    EXPECT_TRUE(within_4_sigma(res.components->components[0], 0.5));
    EXPECT_TRUE(within_4_sigma(res.components->components[1], 1.0 / 3));
    EXPECT_GT(res.components->components[0].attempts, res.components->components[0].used);
  }
  // A box other than the unit one, through the bounds: int over [1, 3] of
  // x = 4 and of x^2 = 26/3.
  {
    const Job job = test::job_from_toml(
        "[[job]]\nname = \"b\"\ndims = 1\nlower = [1.0]\nupper = [3.0]\n"
        "integrand = [\"x[0]\", \"x[0] * x[0]\"]\nsamples = 262144\n");
    const Result res = run_components(job);
    EXPECT_TRUE(within_4_sigma(res.components->components[0], 4));
    EXPECT_TRUE(within_4_sigma(res.components->components[1], 26.0 / 3));
  }
}

TEST(Components, ErrorsAndCovarianceAreHonestOverSeeds) {
  // Over 64 seeds: each component's mean z^2, and each pair's difference
  // z^2 with the error the covariance gives it (var_i + var_j - 2 cov_ij),
  // within [0.5, 1.6]. The first four components are so correlated that
  // their differences' errors are a small part of theirs: a covariance off
  // by a little fails. 64 batches a run: with 63 degrees of freedom the
  // mean z^2 over 64 seeds is 1.03 +- 0.19, so 1.6 is 3 of its sigmas.
  const int seeds = 64;
  for (const char* sampler : {"plain", "stratified"}) {
    std::vector<double> z2(5, 0), d2(10, 0);
    double smallest_ratio = 1;
    for (int seed = 1; seed <= seeds; ++seed) {
      const Result res = run_components(
          components_job(sampler, seed, 1 << 16, kPowers, "batch = 1024\ncovariance = true\n"));
      const auto& c = *res.components;
      ASSERT_EQ(c.covariance.size(), 25u);
      for (std::size_t i = 0; i < 5; ++i) {
        const double z = (c.components[i].estimate - kPowersExact[i]) / c.components[i].standard_error;
        z2[i] += z * z / seeds;
        EXPECT_DOUBLE_EQ(c.covariance[i * 5 + i],
                         c.components[i].standard_error * c.components[i].standard_error);
      }
      std::size_t q = 0;
      for (std::size_t i = 0; i < 5; ++i)
        for (std::size_t j = i + 1; j < 5; ++j, ++q) {
          EXPECT_EQ(c.covariance[i * 5 + j], c.covariance[j * 5 + i]);
          const double var = c.covariance[i * 5 + i] + c.covariance[j * 5 + j] -
                             2 * c.covariance[i * 5 + j];
          ASSERT_GT(var, 0) << sampler << " pair " << i << "," << j;
          smallest_ratio = std::min(
              smallest_ratio, var / (c.covariance[i * 5 + i] + c.covariance[j * 5 + j]));
          const double d = (c.components[i].estimate - c.components[j].estimate) -
                           (kPowersExact[i] - kPowersExact[j]);
          d2[q] += d * d / var / seeds;
        }
    }
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_GT(z2[i], 0.5) << sampler << " component " << i;
      EXPECT_LT(z2[i], 1.6) << sampler << " component " << i;
    }
    for (std::size_t q = 0; q < 10; ++q) {
      EXPECT_GT(d2[q], 0.5) << sampler << " pair " << q;
      EXPECT_LT(d2[q], 1.6) << sampler << " pair " << q;
    }
    // The test has teeth: some difference's error is far below the sum of
    // the variances that independent components would give it.
    EXPECT_LT(smallest_ratio, 0.1) << sampler;
  }
}

TEST(Components, EachComponentIsItsScalarJobBitForBit) {
  // The same points, the same sums in the same order: a component's
  // estimate and error are those of a job of it alone.
  const char* exprs[] = {"1 + x[1]", "x[0] * (1 + x[1])", "x[0] * x[0] * (1 + x[1])",
                         "x[0] * x[0] * x[0] * (1 + x[1])", "x[0] * x[1]"};
  for (const char* sampler : {"plain", "stratified", "latin", "sobol"}) {
    const Result res = run_components(components_job(sampler, 5, 100000));
    for (std::size_t k = 0; k < 5; ++k) {
      const Job alone = components_job(sampler, 5, 100000,
                                       std::string("integrand = \"") + exprs[k] + "\"\n");
      expect_same_bits(res.components->components[k], test::integrate(alone),
                       std::string(sampler) + " component " + std::to_string(k));
    }
  }
}

TEST(Components, SplitAndResumedRunsGiveTheBitsOfOneRun) {
  for (const char* sampler : {"plain", "sobol"}) {
    const Job job =
        components_job(sampler, 3, 100000, kPowers, "batch = 10000\ncovariance = true\n");
    const Result whole = run_components(job);
    auto pj = prepare_job(test::device(), test::cache(), job);
    pj->warm_up();
    ASSERT_EQ(pj->batches(), 10u);
    std::unique_ptr<Reduction> r = pj->start();
    std::uint64_t at = 0;
    for (std::uint64_t cut : {std::uint64_t{3}, std::uint64_t{4}, std::uint64_t{10}}) {
      run_range(*pj, *r, at, cut);
      at = cut;
      r = pj->restore(r->save());
      EXPECT_EQ(r->merged(), cut);
    }
    const Result res = pj->result(*r);
    ASSERT_TRUE(res.components);
    for (std::size_t k = 0; k < 5; ++k)
      expect_same_bits(res.components->components[k], whole.components->components[k],
                       std::string(sampler) + " component " + std::to_string(k));
    for (std::size_t i = 0; i < 25; ++i)
      EXPECT_EQ(double_bits(res.components->covariance[i]), double_bits(whole.components->covariance[i]))
          << sampler << " covariance " << i;
    // A saved state of another shape is refused.
    EXPECT_THROW(pj->restore(nlohmann::json::array()), std::runtime_error);
  }
}

TEST(Components, AComponentLeftUnwrittenIsCountedNotFinite) {
  // A loop the config cannot see through writes out[0] and out[1] only:
  // out[2] reads NaN, so every sample is left out of every component.
  const Job job = components_job(
      "plain", 1, 1 << 14, "components = 3\nintegrand = \"for (int k = 0; k < 2; ++k) out[k] = x[k];\"\n");
  const Result res = test::run_whole(job);
  ASSERT_TRUE(res.components);
  EXPECT_EQ(res.components->components[0].used, 0u);
  EXPECT_EQ(res.components->components[0].nonfinite, 1u << 14);
}

TEST(Components, ATargetErrorStopsWhenEveryComponentMeetsIt) {
  // x0^3 (1 + x1) is the noisiest relative to its value: the run goes on
  // until it too is at 1e-3.
  const Job job = components_job("stratified", 2, 1 << 24, kPowers,
                                 "batch = 4096\ntarget_rel_error = 1e-3\n");
  auto pj = prepare_job(test::device(), test::cache(), job);
  pj->warm_up();
  auto r = pj->start();
  BatchHooks stop;
  stop.batch = [&](std::uint64_t, const BatchRecord&, const Reduction& red) {
    return pj->target_met(red);
  };
  EXPECT_LT(pj->run(0, pj->batches(), *r, stop), pj->batches());
  const Result res = pj->result(*r);
  ASSERT_TRUE(res.components);
  EXPECT_TRUE(res.converged);
  EXPECT_LT(res.estimate.used, 1u << 24);
  for (const Estimate& e : res.components->components)
    EXPECT_LE(e.standard_error, 1e-3 * std::abs(e.estimate));
}

TEST(Components, AGridOfVectorIntegralsIsWithinFourSigmaAtEveryPoint) {
  // int_0^1 exp(-a x) = (1 - e^-a) / a, int_0^1 x exp(-a x) = (1 - e^-a (1 + a)) / a^2.
  const std::string body = "integrand = [\"exp(-a * x[0])\", \"x[0] * exp(-a * x[0])\"]\n";
  for (const char* sampler : {"plain", "stratified", "sobol"}) {
    const Job job = test::job_from_toml(
        std::string("[[job]]\nname = \"g\"\ndims = 1\n") + body +
        "samples = 65536\nbatch = 8192\ncovariance = true\nsampler = \"" + sampler +
        "\"\n[job.grid]\na = [0.5, 2, 8]\n");
    const Result res = run_components(job);
    ASSERT_EQ(res.grid->components.size(), 3u);
    for (std::size_t p = 0; p < 3; ++p) {
      const double a = job.integral().grid.points[p][0];
      const double exact[] = {(1 - std::exp(-a)) / a, (1 - std::exp(-a) * (1 + a)) / (a * a)};
      const ComponentEstimates& c = res.grid->components[p];
      ASSERT_EQ(c.covariance.size(), 4u);
      for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_TRUE(within_4_sigma(c.components[k], exact[k]))
            << sampler << " point " << p << " component " << k;
        EXPECT_EQ(c.components[k].used, 65536u);
      }
    }
  }
}

TEST(Components, AGridPointWithCommonRandomNumbersIsItsOwnVectorJob) {
  // Bit for bit, covariance included; and a split, resumed grid is the
  // whole one's.
  const std::string body = "integrand = [\"exp(-a * x[0])\", \"x[0] * exp(-a * x[0])\"]\n";
  const std::string head = "[[job]]\nname = \"g\"\ndims = 1\n" + body +
                           "samples = 65536\nbatch = 8192\ncovariance = true\n";
  const Job job = test::job_from_toml(head + "common_random_numbers = true\n[job.grid]\na = [0.5, 2]\n");
  const Result whole = run_components(job);
  const Result alone = run_components(test::job_from_toml(head + "params = { a = 2.0 }\n"));
  for (std::size_t k = 0; k < 2; ++k)
    expect_same_bits(whole.grid->components[1].components[k], alone.components->components[k],
                     "component " + std::to_string(k));
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_EQ(double_bits(whole.grid->components[1].covariance[i]),
              double_bits(alone.components->covariance[i]));
  auto pj = prepare_job(test::device(), test::cache(), job);
  pj->warm_up();
  std::unique_ptr<Reduction> r = pj->start();
  std::uint64_t at = 0;
  for (std::uint64_t cut : {std::uint64_t{5}, std::uint64_t{8}, std::uint64_t{16}}) {
    run_range(*pj, *r, at, cut);
    at = cut;
    r = pj->restore(r->save());
  }
  const Result split = pj->result(*r);
  for (std::size_t p = 0; p < 2; ++p)
    for (std::size_t k = 0; k < 2; ++k)
      expect_same_bits(split.grid->components[p].components[k],
                       whole.grid->components[p].components[k],
                       "point " + std::to_string(p) + " component " + std::to_string(k));
}

}  // namespace
}  // namespace strata
