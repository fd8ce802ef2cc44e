// Integrate jobs on the device: analytic integrals within 4 standard errors,
// for several families and dimensions, both samplers and both precisions;
// honest error bars; bit-identical results whatever the work-group size.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <tuple>

#include "core/moments.hpp"
#include "core/reducer.hpp"
#include "integrate/integrate_job.hpp"
#include "rng/philox.hpp"
#include "strata/error.hpp"
#include "strata/result.hpp"
#include "test_support.hpp"
#include "uniforms.hpp"

namespace strata {
namespace {

using test::u01_open_double;
using test::u01_open_float;

using test::integrate;
using test::job_from_toml;
using test::z_score;

struct Family {
  const char* name;
  int dims;
  const char* bounds;  // extra TOML lines
  const char* integrand;
  const char* params;
  double exact;
};

// Genz's oscillatory family: cos(2 pi u + a.x) over [0,1]^d, exact from
// prod (e^{i a_k} - 1) / (i a_k).
double genz_oscillatory(double u, const std::vector<double>& a) {
  std::complex<double> p = std::exp(std::complex<double>(0, 2 * std::numbers::pi * u));
  for (double ak : a)
    p *= (std::exp(std::complex<double>(0, ak)) - 1.0) / std::complex<double>(0, ak);
  return p.real();
}

// Genz's product peak: prod 1 / (c^-2 + (x - w)^2), exact prod c (atan(c(1-w)) + atan(c w)).
double genz_product_peak(double c, double w, int d) {
  return std::pow(c * (std::atan(c * (1 - w)) + std::atan(c * w)), d);
}

const Family kFamilies[] = {
    {"poly3", 3, "", "x[0] + x[1] * x[1] + x[2] * x[2] * x[2]", "", 13.0 / 12.0},
    {"gauss2-box", 2, "lower = -1.0\nupper = 2.0\n", "exp(-x[0] * x[0] - x[1] * x[1])", "",
     std::pow(std::sqrt(std::numbers::pi) / 2 * (std::erf(2.0) + std::erf(1.0)), 2)},
    {"sin1", 1, "upper = 3.141592653589793\n", "sin(x[0])", "", 2.0},
    {"oscillatory5", 5, "",
     "real s = 0;\n  for (int i = 0; i < DIMS; ++i) s += (real)(0.5 + 0.25 * i) * x[i];\n  "
     "return cos(2 * M_PI_F * U + s);",
     "params = { U = 0.3 }\n", genz_oscillatory(0.3, {0.5, 0.75, 1.0, 1.25, 1.5})},
    {"productpeak4", 4, "",
     "real p = 1;\n  for (int i = 0; i < DIMS; ++i) { real t = x[i] - W; p *= 1 / (1 / (C * C) + t "
     "* t); }\n  return p;",
     "params = { C = 3.0, W = 0.4 }\n", genz_product_peak(3.0, 0.4, 4)},
};

std::string family_toml(const Family& f, const char* sampler, const char* precision,
                        std::uint64_t samples, std::uint64_t batch, std::uint64_t seed,
                        const std::string& suffix = "") {
  std::ostringstream s;
  s << "[[job]]\nname = \"" << f.name << "-" << sampler << "-" << precision << suffix
    << "\"\ndims = " << f.dims << "\n"
    << f.bounds << "integrand = \"\"\"\n  " << f.integrand << "\n\"\"\"\n"
    << f.params << "samples = " << samples << "\nbatch = " << batch << "\nsampler = \"" << sampler
    << "\"\nprecision = \"" << precision << "\"\nseed = " << seed << "\n";
  return s.str();
}

using Case = std::tuple<int, const char*, const char*>;
class Analytic : public ::testing::TestWithParam<Case> {};

TEST_P(Analytic, WithinFourSigma) {
  const auto& [fi, sampler, precision] = GetParam();
  const Family& f = kFamilies[fi];
  Job job = job_from_toml(family_toml(f, sampler, precision, 1u << 21, 1u << 16, 1));
  Estimate e = integrate(job);
  EXPECT_EQ(e.used, job.samples);
  EXPECT_EQ(e.nonfinite, 0u);
  EXPECT_GT(e.standard_error, 0);
  // Single precision rounds each sample's value, a bias the sampling error
  // does not see: below kSingleResolution of the value the result warns of
  // it, and the test allows it.
  const double floor =
      std::string(precision) == "single" ? kSingleResolution * std::abs(f.exact) : 0;
  EXPECT_LT(std::abs(e.estimate - f.exact), 4 * e.standard_error + floor)
      << f.name << ": estimate " << e.estimate << " exact " << f.exact << " stderr "
      << e.standard_error;
  // The interval is the estimate +- t(0.975, dof) stderr, with dof the
  // batches less one when the error comes from their spread.
  const double dof = std::string(sampler) == "plain" ? e.used - 1.0 : e.batches - 1.0;
  EXPECT_DOUBLE_EQ(e.ci95_factor, t975(dof));
  EXPECT_NEAR(e.ci95_hi - e.estimate, e.ci95_factor * e.standard_error,
              1e-12 * std::abs(e.estimate));
}

INSTANTIATE_TEST_SUITE_P(Families, Analytic,
                         ::testing::Combine(::testing::Range(0, 5),
                                            ::testing::Values("plain", "stratified", "latin",
                                                              "sobol"),
                                            ::testing::Values("single", "double")),
                         [](const auto& info) {
                           std::string n = std::string(kFamilies[std::get<0>(info.param)].name) +
                                           "_" + std::get<1>(info.param) + "_" +
                                           std::get<2>(info.param);
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

// The reported error must match the real spread over independent seeds.
class HonestSigma : public ::testing::TestWithParam<const char*> {};

TEST_P(HonestSigma, SpreadOverSeedsMatchesReportedError) {
  const Family& f = kFamilies[1];  // a smooth 2-d Gaussian over a box
  test::expect_honest_over_seeds(
      [&](int seed) {
        return job_from_toml(
            family_toml(f, GetParam(), "double", 1u << 16, 1u << 12, seed, "-honest"));
      },
      f.exact);
}

INSTANTIATE_TEST_SUITE_P(Samplers, HonestSigma,
                         ::testing::Values("plain", "stratified", "latin", "sobol"));

TEST(Stratified, BeatsPlainOnASmooth2dIntegrand) {
  const Family& f = kFamilies[1];
  Estimate p =
      integrate(job_from_toml(family_toml(f, "plain", "double", 1u << 20, 1u << 16, 5, "-cmp")));
  Estimate s = integrate(
      job_from_toml(family_toml(f, "stratified", "double", 1u << 20, 1u << 16, 5, "-cmp")));
  EXPECT_LT(s.standard_error * 10, p.standard_error)
      << "plain " << p.standard_error << " stratified " << s.standard_error;
  EXPECT_LT(z_score(s, f.exact), 4.0);
}

TEST(Determinism, BitIdenticalAcrossWorkGroupSizesAndReruns) {
  for (const char* sampler : {"plain", "stratified", "latin", "sobol"}) {
    // A batch that is not a multiple of the chunk and a short last batch.
    Job job = job_from_toml(family_toml(kFamilies[3], sampler, "single", 300007, 20011, 9, "-det"));
    Estimate ref = integrate(job);
    for (std::size_t wg : {0, 1, 3, 16, 64, 0}) {
      Estimate e = integrate(job, wg);
      EXPECT_EQ(e.estimate, ref.estimate) << sampler << " wg " << wg;
      EXPECT_EQ(e.standard_error, ref.standard_error) << sampler << " wg " << wg;
      EXPECT_EQ(e.used, ref.used);
    }
  }
}

TEST(Determinism, ScalarBuildAndDoublePrecisionToo) {
  const std::string branchy = R"([[job]]
name = "det-branchy"
dims = 3
integrand = """
  if (x[0] < 0.5) return x[1] * x[2];
  return x[1] + x[2];
"""
samples = 250003
batch = 16411
sampler = "stratified"
precision = "double"
)";
  Job job = job_from_toml(branchy);
  EXPECT_EQ(prepare(test::device(), test::cache(), job).width, 1);
  Estimate ref = integrate(job);
  EXPECT_LT(z_score(ref, 0.5 * 0.25 + 0.5 * 1.0), 4.0);
  for (std::size_t wg : {1, 5, 64}) {
    Estimate e = integrate(job, wg);
    EXPECT_EQ(e.estimate, ref.estimate) << "wg " << wg;
    EXPECT_EQ(e.standard_error, ref.standard_error) << "wg " << wg;
  }
}

// The device draws exactly the numbers the host Philox gives for the same
// (seed, stream, index): three one-sample batches of x[k].
TEST(Determinism, DeviceSamplesMatchHostPhilox) {
  for (int k = 0; k < 4; ++k) {
    for (const char* precision : {"single", "double"}) {
      std::ostringstream t;
      t << "[[job]]\nname = \"host-match\"\ndims = 4\nintegrand = \"x[" << k
        << "]\"\nsamples = 3\nbatch = 1\nsampler = \"plain\"\nseed = 12345\nprecision = \""
        << precision << "\"\n";
      Job job = job_from_toml(t.str());
      Estimate e = integrate(job);
      Moments m;
      for (std::uint32_t i = 0; i < 3; ++i) {
        const bool single = std::string(precision) == "single";
        // Single: block k/4, word k%4. Double: block k/2, words 2(k%2), 2(k%2)+1.
        const std::uint32_t block = single ? k / 4 : k / 2;
        auto w = philox4x32_10({i, 0, block, job.stream()}, {12345, 0});
        double u = single ? static_cast<double>(u01_open_float(w[k % 4]))
                          : u01_open_double(w[2 * (k % 2)], w[2 * (k % 2) + 1]);
        m.merge(Moments{1, u, 0});
      }
      EXPECT_EQ(e.estimate, m.mean) << precision << " x[" << k << "]";
    }
  }
}

// Large mean, small spread: the variance must survive the cancellation that
// a plain sum of squares would suffer.
TEST(Numerics, LargeMeanSmallSpread) {
  Job job = job_from_toml(R"([[job]]
name = "offset"
dims = 1
integrand = "1.0e6 + 1.0e-3 * x[0]"
samples = 1048576
batch = 65536
sampler = "plain"
precision = "double"
)");
  Estimate e = integrate(job);
  const double var = 1e-6 / 12;  // of 1e-3 U(0,1)
  // The sample variance of N uniforms has relative sd sqrt(0.8 / N) ~ 9e-4.
  EXPECT_NEAR(e.variance / var, 1.0, 4 * std::sqrt(0.8 / 1048576.0));
  EXPECT_LT(z_score(e, 1e6 + 5e-4), 4.0);
}

TEST(Determinism, SeedsAndNamesGiveIndependentStreams) {
  const Family& f = kFamilies[0];
  Estimate a =
      integrate(job_from_toml(family_toml(f, "plain", "double", 1u << 14, 1u << 10, 1, "-s")));
  Estimate b =
      integrate(job_from_toml(family_toml(f, "plain", "double", 1u << 14, 1u << 10, 2, "-s")));
  Estimate c =
      integrate(job_from_toml(family_toml(f, "plain", "double", 1u << 14, 1u << 10, 1, "-t")));
  EXPECT_NE(a.estimate, b.estimate);
  EXPECT_NE(a.estimate, c.estimate);
}

TEST(Integrate, TailBatchAndTinyBatches) {
  const Family& f = kFamilies[2];
  // A plain job keeps its short last batch; a replicated one runs whole
  // batches only, and says how many samples it dropped.
  Estimate p =
      integrate(job_from_toml(family_toml(f, "plain", "double", 100003, 10000, 3, "-tail")));
  EXPECT_EQ(p.used, 100003u);
  EXPECT_EQ(p.batches, 11u);
  EXPECT_LT(z_score(p, f.exact), 4.0);
  for (const char* sampler : {"stratified", "latin", "sobol"}) {
    Job j = job_from_toml(family_toml(f, sampler, "double", 100003, 8192, 3, "-tail"));
    EXPECT_EQ(j.samples, 98304u) << sampler;
    EXPECT_EQ(j.requested_samples, 100003u);
    Estimate e = integrate(j);
    EXPECT_EQ(e.used, 98304u);
    EXPECT_EQ(e.batches, 12u);
    EXPECT_LT(z_score(e, f.exact), 4.0);
  }
  Estimate t = integrate(job_from_toml(family_toml(f, "plain", "double", 1000, 7, 3, "-tiny")));
  EXPECT_EQ(t.used, 1000u);
  EXPECT_LT(z_score(t, f.exact), 4.0);
}

TEST(Integrate, NonFiniteSamplesAreCountedAndLeftOut) {
  // A branch on x does not compile with vector lanes: this also exercises the
  // scalar fallback.
  Job job = job_from_toml(R"([[job]]
name = "nan-quarter"
dims = 1
integrand = """
  if (x[0] < 0.25) return NAN;
  if (x[0] > 0.875) return INFINITY;
  return 2;
"""
samples = 1000000
batch = 65536
sampler = "plain"
)");
  int lanes = 0;
  Estimate e = integrate(job, 0, &lanes);
  EXPECT_EQ(lanes, 1);
  const double n = 1e6, q = 0.375;
  EXPECT_LT(std::abs(static_cast<double>(e.nonfinite) - n * q), 4 * std::sqrt(n * q * (1 - q)));
  EXPECT_EQ(e.used + e.nonfinite, 1000000u);
  EXPECT_EQ(e.estimate, 2.0);
  EXPECT_EQ(e.standard_error, 0.0);
}

// Many dimensions: more axes than a batch can stratify (100 > log2(2^14)),
// and more than the vector build takes (300 > 256).
TEST(Integrate, HighDimensions) {
  Job hundred = job_from_toml(R"([[job]]
name = "dims-100"
dims = 100
integrand = """
  real s = 0;
  for (int i = 0; i < DIMS; ++i) s += x[i];
  return s / DIMS;
"""
samples = 524288
batch = 16384
sampler = "stratified"
)");
  Estimate e = integrate(hundred);
  EXPECT_LT(z_score(e, 0.5), 4.0);
  Job three = job_from_toml(R"([[job]]
name = "dims-300"
dims = 300
integrand = "x[0] + 2 * x[299]"
samples = 262144
batch = 16384
sampler = "plain"
)");
  int lanes = 0;
  Estimate f = integrate(three, 0, &lanes);
  EXPECT_EQ(lanes, 1);
  EXPECT_LT(z_score(f, 1.5), 4.0);
}

TEST(Integrate, ScalarLookingIntegrandsGetVectorLanes) {
  Job job =
      job_from_toml(family_toml(kFamilies[4], "plain", "single", 1u << 14, 1u << 10, 1, "-lanes"));
  EXPECT_EQ(prepare(test::device(), test::cache(), job).width, 16);
  job.integral().precision = Precision::Double;
  EXPECT_EQ(prepare(test::device(), test::cache(), job).width, 8);
}

TEST(Integrate, CompileErrorsPointIntoTheConfig) {
  Job job = job_from_toml(R"([[job]]
name = "broken"
dims = 2
integrand = """
  real s = x[0];
  return s + undefined_thing;
"""
samples = 1000
)");
  try {
    prepare(test::device(), test::cache(), job);
    FAIL() << "expected a BuildError";
  } catch (const BuildError& e) {
    EXPECT_NE(e.log().find("test.toml:6:"), std::string::npos) << e.log();
    EXPECT_NE(e.log().find("undefined_thing"), std::string::npos) << e.log();
  }
}

}  // namespace
}  // namespace strata
