// VEGAS+ on the device: analytic integrals within 4 sigma on every domain,
// honest errors over seeds, the gain on a narrow peak, identical bits for any
// work-group size, and the flag on an estimate it cannot trust.
#include "integrate/vegas.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "integrate/vegas_integrator.hpp"
#include "strata/config.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::job_from_toml;
using test::z_score;

// A vegas job: `body` holds dims, bounds, integrand and any other keys.
// Its averaged samples are the VEGAS+ iterations (points = "random") that
// these tests are of, unless `body` says otherwise (vegas_nets_test.cpp
// has the nets).
Job vegas_job(const std::string& body, std::uint64_t samples, int seed,
              const char* precision = "double") {
  std::ostringstream s;
  s << "[[job]]\nname = \"v\"\nsampler = \"vegas\"\nsamples = " << samples << "\nseed = " << seed
    << "\nprecision = \"" << precision << "\"\n"
    << body;
  if (body.find("points") == std::string::npos) s << "points = \"random\"\n";
  return job_from_toml(s.str());
}

const char* kGauss4 = R"toml(dims = 4
integrand = "real s = 0; for (int i = 0; i < DIMS; ++i) { real d = x[i] - 0.4; s += d * d; } return exp(-s * 200);"
)toml";

// prod over 4 axes of int_0^1 exp(-200 (t - 0.4)^2) dt
double gauss4_exact() {
  const double a = std::sqrt(200.0);
  return std::pow(std::sqrt(std::numbers::pi) / (2 * a) * (std::erf(a * 0.6) + std::erf(a * 0.4)),
                  4);
}

TEST(Vegas, PeakWithinFourSigmaInBothPrecisions) {
  for (const char* p : {"double", "single"}) {
    const Estimate e = test::integrate(vegas_job(kGauss4, 1 << 20, 1, p));
    EXPECT_LT(std::abs(z_score(e, gauss4_exact())), 4) << p << ": " << e.estimate;
    EXPECT_LT(e.standard_error, 1e-3 * gauss4_exact()) << p;
    EXPECT_EQ(e.batches, 5u);  // the averaged iterations
  }
}

TEST(Vegas, DeepStrataKeepEachIterationsErrorSteady) {
  // A 2-d Gaussian at 2^20 samples: up to 102 hypercubes per axis in the
  // warm-up. With 242 intervals (11 to each of 22 warm-up hypercubes per
  // axis, trained on each sample's (f J)^2) the first averaged iteration's
  // error was 1.8 times the second's (with 5 iterations and 153 intervals,
  // 9 times the fifth's): the map's tail
  // intervals had grown too wide for the hypercubes to cut, and the
  // averaged iterations, trained on hypercube variances, were undoing it.
  // With intervals no finer than the warm-up's hypercubes every iteration
  // trains on hypercube variances, and the averaged iterations' errors
  // agree.
  const std::string body = R"toml(dims = 2
integrand = "real a = 17.4 * (x[0] - 0.51), b = 32.6 * (x[1] - 0.83); return exp(-a * a - b * b);"
)toml";
  for (int seed = 1; seed <= 3; ++seed) {
    IntegrateBuild p = prepare(test::device(), test::cache(), vegas_job(body, 1 << 20, seed));
    const int bins = vegas_bins(p.job);
    EXPECT_EQ(plan_vegas_hypercubes(p.job.integral().vegas.warmup_samples, 2, bins).per_axis % bins,
              0);
    const VegasOutcome o = run_vegas(test::device(), p, {});
    ASSERT_EQ(o.average.dof, 1);  // 2 averaged iterations in 2 dimensions
    const double first = o.iterations[o.iterations.size() - 2].standard_error;
    const double last = o.iterations.back().standard_error;
    EXPECT_LT(std::max(first, last) / std::min(first, last), 1.3) << "seed " << seed;
    EXPECT_TRUE(o.reliable) << "seed " << seed;
  }
}

TEST(Vegas, AThreeDGaussiansAveragedIterationsKeepASteadyError) {
  // 72 hypercubes per axis and 216 intervals: trained on each sample's
  // (f J)^2, the map moves towards J ~ 1/f, whose wide tail intervals the
  // hypercubes cut worse, and each averaged iteration's error grew on the
  // one before's (by 1.3 times over the five). An averaged iteration whose
  // error grows puts the map back to the one before and freezes it.
  const std::string body = R"toml(dims = 3
integrand = """
  real a = 2.0 * (x[0] - 0.3), b = 3.5 * (x[1] - 0.6), c = 1.5 * (x[2] - 0.45);
  return exp(-a * a - b * b - c * c);
"""
)toml";
  // A product of error functions, as the Genz Gaussian's.
  double exact = 1;
  const double a[] = {2.0, 3.5, 1.5}, u[] = {0.3, 0.6, 0.45};
  for (int i = 0; i < 3; ++i)
    exact *= std::sqrt(std::numbers::pi) / (2 * a[i]) *
             (std::erf(a[i] * (1 - u[i])) + std::erf(a[i] * u[i]));
  for (int seed = 1; seed <= 3; ++seed) {
    IntegrateBuild p = prepare(test::device(), test::cache(), vegas_job(body, 1 << 22, seed));
    const VegasOutcome o = run_vegas(test::device(), p, {});
    ASSERT_EQ(o.average.dof, 4);  // 5 averaged iterations from 3 dimensions on
    std::vector<double> errs;
    for (std::size_t i = o.iterations.size() - 5; i < o.iterations.size(); ++i)
      errs.push_back(o.iterations[i].standard_error);
    const auto [lo, hi] = std::minmax_element(errs.begin(), errs.end());
    EXPECT_LT(*hi / *lo, 1.2) << "seed " << seed;
    EXPECT_LT(errs.back() / errs.front(), 1.1) << "seed " << seed;
    EXPECT_TRUE(o.reliable) << "seed " << seed;
    EXPECT_LT(std::abs(o.average.estimate - exact) / o.average.standard_error, 4) << "seed " << seed;
  }
}

TEST(Vegas, BoxAndParametersWithinFourSigma) {
  // int over [-1,2] x [0,3] of exp(-A (x^2 + y^2)): separable error functions.
  const std::string body = R"toml(dims = 2
lower = [-1.0, 0.0]
upper = [2.0, 3.0]
params = { A = 3.0 }
integrand = "exp(-A * (x[0] * x[0] + x[1] * x[1]))"
)toml";
  const double s = std::sqrt(3.0);
  const double exact = std::sqrt(std::numbers::pi) / (2 * s) * (std::erf(2 * s) + std::erf(s)) *
                       std::sqrt(std::numbers::pi) / (2 * s) * std::erf(3 * s);
  const Estimate e = test::integrate(vegas_job(body, 1 << 19, 3));
  EXPECT_LT(std::abs(z_score(e, exact)), 4) << e.estimate << " vs " << exact;
}

TEST(Vegas, EveryDomainWithinFourSigma) {
  // Hemisphere: int z^4 dw = 2 pi / 5; sphere: int x^2 dw = 4 pi / 3;
  // simplex (3-d): int x0 x1 x2 = 1 / 6! = 1/720.
  struct Case {
    const char* body;
    double exact;
  };
  const Case cases[] = {
      {"domain = \"hemisphere\"\nintegrand = \"x[2] * x[2] * x[2] * x[2]\"\n",
       2 * std::numbers::pi / 5},
      {"domain = \"sphere\"\nintegrand = \"x[0] * x[0]\"\n", 4 * std::numbers::pi / 3},
      {"domain = \"simplex\"\ndims = 3\nintegrand = \"x[0] * x[1] * x[2]\"\n", 1.0 / 720},
  };
  for (const auto& c : cases) {
    const Estimate e = test::integrate(vegas_job(c.body, 1 << 18, 2));
    EXPECT_LT(std::abs(z_score(e, c.exact)), 4) << c.body << e.estimate;
  }
}

TEST(Vegas, ComposesWithTheCosineLobe) {
  // cos^3(theta) over the hemisphere (2 pi / 4) with the cosine lobe: vegas
  // adapts to what is left, f / p = pi cos^2. (With f / p constant its map
  // would still move on the histogram's noise, so vegas is never exactly
  // zero-variance the way the lobe alone is.)
  const std::string body =
      "domain = \"hemisphere\"\nimportance = { method = \"cosine\" }\n"
      "integrand = \"x[2] * x[2] * x[2]\"\n";
  const Estimate e = test::integrate(vegas_job(body, 1 << 18, 1));
  EXPECT_LT(std::abs(z_score(e, std::numbers::pi / 2)), 4) << e.estimate;
  EXPECT_LT(e.standard_error, 1e-3);
}

TEST(Vegas, ManyDimensionsStratifySomeAxesInBothPrecisions) {
  // A 40-d product of (1 + (x - 1/2)/4) integrates to 1; 2^20 samples are
  // too few for 2 strata on every axis, so the first ones get them.
  const std::string body =
      "dims = 40\nintegrand = \"real p = 1; for (int i = 0; i < DIMS; ++i) p *= 1 + (x[i] - "
      "0.5f) / 4; return p;\"\n";
  for (const char* p : {"double", "single"}) {
    const Estimate e = test::integrate(vegas_job(body, 1 << 20, 3, p));
    EXPECT_LT(std::abs(z_score(e, 1.0)), 4) << p << ": " << e.estimate << " ± " << e.standard_error;
  }
}

TEST(Vegas, ErrorIsHonestOverSeeds) {
  // 96 seeds: the spread of 32 estimates is itself only good to about 13%,
  // too loose for the 0.7-1.3 band (seeds 1-32 alone give a ratio of 0.76,
  // seeds 33-96 0.89).
  test::expect_honest_over_seeds([](int seed) { return vegas_job(kGauss4, 1 << 17, seed); },
                                 gauss4_exact(), 96);
}

TEST(Vegas, BeatsPlainTenfoldOnANarrowPeak) {
  // The issue's 8-d Gaussian of width 0.03 per axis.
  const std::string body = R"toml(dims = 8
integrand = "real s = 0; for (int i = 0; i < DIMS; ++i) { real d = x[i] - 0.5; s += d * d; } return exp(-s / (2 * 0.03 * 0.03));"
)toml";
  const double exact =
      std::pow(0.03 * std::sqrt(2 * std::numbers::pi) * std::erf(0.5 / (0.03 * std::sqrt(2.0))), 8);
  const Estimate v = test::integrate(vegas_job(body, 1 << 21, 1));
  Job plain = vegas_job(body, 1 << 21, 1);
  plain.sampler = Sampler::Plain;
  plain.batch = 1 << 16;
  const Estimate p = test::integrate(plain);
  EXPECT_LT(std::abs(z_score(v, exact)), 4);
  EXPECT_LT(v.standard_error * 10, p.standard_error)
      << v.standard_error << " vs plain " << p.standard_error;
}

TEST(Vegas, BitsDoNotDependOnTheWorkGroupSize) {
  const Job job = vegas_job(kGauss4, 300000, 5);
  const Estimate a = test::integrate(job, 1), b = test::integrate(job, 4),
                 c = test::integrate(job, 16);
  EXPECT_EQ(a.estimate, b.estimate);
  EXPECT_EQ(a.estimate, c.estimate);
  EXPECT_EQ(a.standard_error, b.standard_error);
  EXPECT_EQ(a.standard_error, c.standard_error);
}

TEST(Vegas, SeedsChangeTheNumbers) {
  EXPECT_NE(test::integrate(vegas_job(kGauss4, 100000, 1)).estimate,
            test::integrate(vegas_job(kGauss4, 100000, 2)).estimate);
}

TEST(Vegas, CountsNonFiniteSamplesAndDistrustsTheResult) {
  IntegrateBuild p =
      prepare(test::device(), test::cache(),
              vegas_job("dims = 1\nintegrand = \"x[0] < 0.001 ? NAN : x[0]\"\n", 1 << 16, 1));
  const VegasOutcome o = run_vegas(test::device(), p, {});
  EXPECT_GT(o.estimate.nonfinite, 0u);
  EXPECT_FALSE(o.reliable);
  EXPECT_TRUE(std::isfinite(o.estimate.estimate));
  EXPECT_NEAR(o.estimate.estimate, 0.5, 0.01);
}

TEST(Vegas, FlagsIterationsThatDisagree) {
  // A 4-d spike of width 0.01 with too few samples to find it steadily.
  const std::string body = R"toml(dims = 4
integrand = "real s = 0; for (int i = 0; i < DIMS; ++i) { real d = x[i] - 0.7; s += d * d; } return exp(-s / (2 * 0.01 * 0.01));"
)toml";
  const double exact = std::pow(0.01 * std::sqrt(2 * std::numbers::pi), 4);
  int flagged = 0;
  for (int seed = 1; seed <= 16; ++seed) {
    IntegrateBuild p = prepare(test::device(), test::cache(), vegas_job(body, 20000, seed));
    const VegasOutcome o = run_vegas(test::device(), p, {});
    if (!o.reliable) {
      ++flagged;
      // For iterations that disagree: in their estimates (chi^2), or in
      // their errors (one that drew the spike when the others missed it).
      ASSERT_FALSE(o.doubts.empty());
      const bool chi2 = o.doubts[0].find("disagree") != std::string::npos;
      EXPECT_TRUE(chi2 || o.doubts[0].find("median iteration") != std::string::npos) << o.doubts[0];
      if (chi2) EXPECT_LT(o.average.q, kVegasMinQ);
    }
  }
  // (4 of them; with intervals of any width, before kVegasMaxWidthRatio,
  // 5 of the first 8.)
  EXPECT_GE(flagged, 3) << "of 16 seeds at 20000 samples";
  // With fifty times the samples the map finds it, and the estimates are
  // trusted.
  for (int seed = 1; seed <= 4; ++seed) {
    IntegrateBuild p = prepare(test::device(), test::cache(), vegas_job(body, 1000000, seed));
    const VegasOutcome o = run_vegas(test::device(), p, {});
    EXPECT_TRUE(o.reliable) << "seed " << seed << ", chi2/dof " << o.average.chi2_dof;
    EXPECT_LT(std::abs(z_score(o.estimate, exact)), 4) << "seed " << seed;
  }
}

TEST(Vegas, AStepAcrossTheMapLeavesNoRareTail) {
  // A step across the map's intervals: f = 2 x1 where x0 < 1/2, else 0.
  // Refined on (f J)^2 alone, the interval that straddles the step stayed
  // wide (most of it sees f = 0), its part below the step was sampled
  // hundreds of times more thinly than its neighbour, and iterations that
  // missed it reported errors far too small, several seeds more than 4
  // sigma off without a flag (docs/SAMPLERS.md). With no interval more than
  // kVegasMaxWidthRatio times its neighbour's width, the straddling one is
  // cut up and the estimates are trusted to within their errors.
  const std::string body = R"toml(dims = 3
integrand = "return 2 * x[1] * step(x[0], (real)0.5);"
)toml";
  int off3 = 0;
  for (int seed = 1; seed <= 16; ++seed) {
    IntegrateBuild p = prepare(test::device(), test::cache(), vegas_job(body, 400000, seed));
    const VegasOutcome o = run_vegas(test::device(), p, {});
    if (!o.reliable) continue;
    const double z = std::abs(z_score(o.estimate, 0.5));
    EXPECT_LT(z, 5) << "seed " << seed;
    off3 += z > 3;
  }
  EXPECT_LE(off3, 2) << "of 16 seeds";
}

}  // namespace
}  // namespace strata
