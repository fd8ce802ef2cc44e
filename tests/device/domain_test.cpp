// Domains and importance sampling: integrals over directions and the simplex
// with every point set, the cosine lobe's zero variance where p has the shape
// of f, and honest errors (the configs that make no sense are refused in
// unit/domain_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <tuple>

#include "strata/config.hpp"
#include "strata/error.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

constexpr double kPi = std::numbers::pi;

struct DomainCase {
  const char* name;
  const char* toml;  // keys besides name, sampler, samples
  double exact;
};

// Exact values: over the unit hemisphere (z up) and sphere in solid angle,
// integral of z^2 = 2 pi / 3, of x^2 = 4 pi / 3; over the simplex,
// integral of x^a y^b z^c = a! b! c! / (a + b + c + 3)!.
const DomainCase kCases[] = {
    {"hemi-z2", "domain = \"hemisphere\"\nintegrand = \"x[2] * x[2]\"\n", 2 * kPi / 3},
    {"hemi-xz", "domain = \"hemisphere\"\nintegrand = \"1 + x[0] * x[2] + x[1]\"\n", 2 * kPi},
    {"sphere-x2", "domain = \"sphere\"\nintegrand = \"x[0] * x[0]\"\n", 4 * kPi / 3},
    {"sphere-exp", "domain = \"sphere\"\nintegrand = \"exp(x[2])\"\n",
     2 * kPi*(std::exp(1.0) - std::exp(-1.0))},
    {"simplex3", "domain = \"simplex\"\ndims = 3\nintegrand = \"x[0] * x[1] * x[2]\"\n", 1.0 / 720},
    {"simplex5", "domain = \"simplex\"\ndims = 5\nintegrand = \"x[0] + x[4] * x[4]\"\n",
     1.0 / 720 + 2.0 / 5040},
    {"cosine-lobe",
     "domain = \"hemisphere\"\nimportance = { method = \"cosine\" }\n"
     "integrand = \"exp(x[2])\"\n",
     2 * kPi*(std::exp(1.0) - 1)},
    // (f / p must stay bounded: a lobe narrower than f has infinite variance.)
    {"cosine-lobe4",
     "domain = \"hemisphere\"\nimportance = { method = \"cosine\", exponent = 4 }\n"
     "integrand = \"pow(x[2], 4.0) * (1 + x[0])\"\n",
     2 * kPi / 5},
};

using Param = std::tuple<int, const char*>;
class OnDomains : public ::testing::TestWithParam<Param> {};

TEST_P(OnDomains, WithinFourSigma) {
  const auto& [ci, sampler] = GetParam();
  const DomainCase& c = kCases[ci];
  Job job = test::job_from_toml(std::string("[[job]]\nname = \"") + c.name + "\"\n" + c.toml +
                                "samples = 2097152\nsampler = \"" + sampler + "\"\n");
  const Estimate e = test::integrate(job);
  EXPECT_GT(e.standard_error, 0);
  EXPECT_LT(std::abs(e.estimate - c.exact), 4 * e.standard_error + 1e-13 * std::abs(c.exact))
      << c.name << ": " << e.estimate << " vs " << c.exact << " ± " << e.standard_error;
}

INSTANTIATE_TEST_SUITE_P(All, OnDomains,
                         ::testing::Combine(::testing::Range(0, 8),
                                            ::testing::Values("plain", "stratified", "latin",
                                                              "sobol")),
                         [](const auto& info) {
                           std::string n = std::string(kCases[std::get<0>(info.param)].name) + "_" +
                                           std::get<1>(info.param);
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// When p has the shape of f, f / p is a constant: the estimate is exact and
// the variance zero, up to rounding, with every point set.
TEST(Cosine, ZeroVarianceWhenTheLobeIsTheIntegrand) {
  struct Z {
    const char* exponent;
    const char* f;
    double exact;
  };
  for (const Z& z : {Z{"1", "x[2]", kPi}, Z{"3", "x[2] * x[2] * x[2]", kPi / 2},
                     Z{"0", "1", 2 * kPi}, Z{"2.5", "pow(x[2], 2.5)", 2 * kPi / 3.5}})
    for (const char* sampler : {"plain", "sobol"}) {
      Job job = test::job_from_toml(
          std::string("[[job]]\nname = \"lobe\"\ndomain = \"hemisphere\"\n") +
          "importance = { method = \"cosine\", exponent = " + z.exponent + " }\nintegrand = \"" +
          z.f + "\"\nsamples = 1048576\nsampler = \"" + sampler + "\"\n");
      const Estimate e = test::integrate(job);
      EXPECT_NEAR(e.estimate, z.exact, 1e-12 * z.exact) << z.exponent << " " << sampler;
      EXPECT_LT(e.standard_error, 1e-12 * z.exact) << z.exponent << " " << sampler;
    }
}

// Without the lobe, the same integral has an error of its own; with it, the
// error of a nearby integrand falls a long way.
TEST(Cosine, BeatsUniformDirectionsOnAPeakedIntegrand) {
  auto job = [](const char* importance) {
    return test::job_from_toml(std::string("[[job]]\nname = \"peak\"\ndomain = \"hemisphere\"\n") +
                               importance +
                               "integrand = \"pow(x[2], 8.0) * (1 + 0.1 * x[0])\"\n"
                               "samples = 1048576\nsampler = \"plain\"\n");
  };
  const Estimate uniform = test::integrate(job(""));
  const Estimate lobe =
      test::integrate(job("importance = { method = \"cosine\", exponent = 8 }\n"));
  const double exact = 2 * kPi / 9;
  EXPECT_LT(std::abs(lobe.estimate - exact), 4 * lobe.standard_error);
  EXPECT_LT(std::abs(uniform.estimate - exact), 4 * uniform.standard_error);
  EXPECT_GT(uniform.standard_error / lobe.standard_error, 10.0);
}

class HonestOnDomains : public ::testing::TestWithParam<const char*> {};

TEST_P(HonestOnDomains, SpreadOverSeedsMatchesReportedError) {
  test::expect_honest_over_seeds(
      [&](int seed) {
        return test::job_from_toml(std::string("[[job]]\nname = \"honest-sphere\"\n") +
                                   "domain = \"sphere\"\nintegrand = \"exp(x[2]) + x[0]\"\n"
                                   "samples = 65536\nbatch = 4096\nsampler = \"" +
                                   GetParam() + "\"\nseed = " + std::to_string(seed) + "\n");
      },
      2 * kPi * (std::exp(1.0) - std::exp(-1.0)));
}

INSTANTIATE_TEST_SUITE_P(Samplers, HonestOnDomains,
                         ::testing::Values("plain", "stratified", "latin", "sobol"));

// A density of the integrand's own shape on every axis: f / p is 1.
TEST(InverseCdf, ZeroVarianceWhenThePdfIsTheIntegrand) {
  for (const char* sampler : {"plain", "stratified", "latin", "sobol"}) {
    Job job = test::job_from_toml(std::string(R"toml([[job]]
name = "icdf-shape"
dims = 3
integrand = "8 * x[0] * x[1] * x[2]"
importance = { method = "inverse_cdf", pdf = "2 * t", inverse_cdf = "sqrt(u)" }
samples = 262144
sampler = ")toml") + sampler + "\"\n");
    const Estimate e = test::integrate(job);
    EXPECT_NEAR(e.estimate, 1.0, 1e-13) << sampler;
    EXPECT_LT(e.standard_error, 1e-13) << sampler;
  }
}

// One expression per axis, with a parameter: an exponential density on
// [0, L] for the first axis and a linear one on the second.
TEST(InverseCdf, OnePerAxisWithinFourSigma) {
  const char* toml = R"toml([[job]]
name = "icdf-axes"
dims = 2
upper = [5.0, 1.0]
params = { L = 5.0 }
integrand = "x[0] * exp(-x[0]) * (1 + x[1])"
importance = { method = "inverse_cdf", pdf = ["exp(-t) / (1 - exp(-L))", "2 * t"], inverse_cdf = ["-log(1 - u * (1 - exp(-L)))", "sqrt(u)"] }
samples = 1048576
sampler = "plain"
)toml";
  const Estimate e = test::integrate(test::job_from_toml(toml));
  const double exact = (1 - 6 * std::exp(-5.0)) * 1.5;
  EXPECT_LT(std::abs(e.estimate - exact), 4 * e.standard_error) << e.estimate << " vs " << exact;
  EXPECT_GT(e.standard_error, 0);
}

// A mistake in the density is reported at its line in the config.
TEST(InverseCdf, CompileErrorsPointIntoTheConfig) {
  std::vector<ConfigIssue> issues;
  auto jobs = parse_config(R"toml([[job]]
name = "icdf-typo"
dims = 1
integrand = "x[0]"
samples = 1000
importance = { method = "inverse_cdf", pdf = "2 * tt", inverse_cdf = "sqrt(u)" }
)toml",
                           "typo.toml", {}, issues);
  ASSERT_TRUE(issues.empty());
  try {
    prepare(test::device(), test::cache(), jobs.at(0));
    FAIL() << "a pdf with an undeclared name compiled";
  } catch (const BuildError& e) {
    EXPECT_NE(e.log().find("typo.toml:6"), std::string::npos) << e.log();
  }
}

}  // namespace
}  // namespace strata
