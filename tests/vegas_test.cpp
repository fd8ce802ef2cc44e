// VEGAS+: the map, the hypercube allocation and the iteration average on
// the host; on the device, analytic integrals within 4 sigma on every
// domain, honest errors over seeds, the gain on a narrow peak, identical
// bits for any work-group size, and the flag on an estimate it cannot trust.
#include "strata/vegas.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>
#include <sstream>

#include "cli_support.hpp"
#include "strata/vegas_integrator.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::job_from_toml;
using test::z_score;

TEST(VegasMap, StartsAsTheIdentity) {
  VegasMap m(3, 16);
  const double y[3] = {0.1, 0.55, 0.999};
  double x[3];
  EXPECT_DOUBLE_EQ(m.map(y, x), 1.0);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(x[d], y[d], 1e-15);
}

TEST(VegasMap, RefineMovesIntervalsToTheWeight) {
  const int B = 50;
  VegasMap m(2, B);
  // Axis 0: all the weight in [0.2, 0.3); axis 1: none at all.
  std::vector<double> hist(2 * B, 0.0);
  for (int i = 10; i < 15; ++i) hist[i] = 1.0;
  for (int round = 0; round < 5; ++round) m.refine(hist, 1.0);
  int inside = 0;
  for (int i = 0; i < B; ++i) {
    EXPECT_LT(m.edge(0, i), m.edge(0, i + 1));
    inside += m.edge(0, i) >= 0.19 && m.edge(0, i + 1) <= 0.31;
  }
  EXPECT_GT(inside, B / 2);
  EXPECT_EQ(m.edge(0, 0), 0.0);
  EXPECT_EQ(m.edge(0, B), 1.0);
  for (int i = 0; i <= B; ++i) EXPECT_DOUBLE_EQ(m.edge(1, i), static_cast<double>(i) / B);
  // The intervals still tile [0, 1].
  double widths = 0;
  for (int i = 0; i < B; ++i) widths += m.edge(0, i + 1) - m.edge(0, i);
  EXPECT_NEAR(widths, 1.0, 1e-12);
}

TEST(VegasMap, FlatWeightKeepsEvenIntervals) {
  VegasMap m(1, 32);
  m.refine(std::vector<double>(32, 3.0), 0.5);
  for (int i = 0; i <= 32; ++i) EXPECT_NEAR(m.edge(0, i), i / 32.0, 1e-12);
}

TEST(VegasStrata, AsManyHypercubesAsTwoSamplesEachAllowCommensurateWithTheMap) {
  EXPECT_EQ(most_vegas_strata(1000, 2), 22);  // 484 <= 500 < 529
  EXPECT_EQ(most_vegas_strata(754974, 8), 4);
  EXPECT_EQ(most_vegas_strata(100, 20), 1);
  // Fewer strata than intervals: strata made of whole intervals; more:
  // intervals cut into equal strata.
  EXPECT_EQ(plan_vegas_strata(1000, 2, 256).per_axis, 16);
  EXPECT_EQ(plan_vegas_strata(1000, 2, 256).hypercubes, 256u);
  EXPECT_EQ(plan_vegas_strata(1000, 2, 7).per_axis, 21);

  EXPECT_EQ(plan_vegas_strata(754974, 2, 204).per_axis, 612);
  EXPECT_EQ(plan_vegas_strata(std::uint64_t{1} << 30, 1, 256).hypercubes, kMaxVegasHypercubes);
  // The default map: 256 intervals, or a multiple of the strata below it,
  // or a divisor of them near it.
  EXPECT_EQ(default_vegas_bins(754974, 8), 256);
  EXPECT_EQ(default_vegas_bins(1000, 2), 242);    // 22 * 11
  EXPECT_EQ(default_vegas_bins(754974, 2), 204);  // 612 = 3 * 204
  for (std::uint64_t n : {1000ull, 50000ull, 754974ull, 1ull << 24})
    for (int d : {1, 2, 3, 5, 8}) {
      const int b = default_vegas_bins(n, d);
      const int m = plan_vegas_strata(n, d, b).per_axis;
      EXPECT_TRUE(m % b == 0 || b % m == 0) << n << " " << d;
    }
}

TEST(VegasAllocation, SumsExactlyAndGivesEachAtLeastTwo) {
  const std::uint64_t n = 10007, H = 1000;
  auto even = allocate_vegas(n, H, {}, 0.75);
  EXPECT_EQ(std::accumulate(even.begin(), even.end(), std::uint64_t{0}), n);
  for (auto k : even) EXPECT_TRUE(k == 10 || k == 11);
  std::vector<double> sigma(H, 0.0);
  sigma[7] = 1.0;
  sigma[500] = 16.0;
  auto a = allocate_vegas(n, H, sigma, 0.75);
  EXPECT_EQ(std::accumulate(a.begin(), a.end(), std::uint64_t{0}), n);
  for (auto k : a) EXPECT_GE(k, 2u);
  // The spare n - 2H go as sigma^0.75: 1 : 8 (each rounded by under 1).
  EXPECT_NEAR((a[500] - 2.0) / (a[7] - 2.0), 8.0, 9.0 / (a[7] - 2.0));
  EXPECT_NEAR(a[7] + a[500] - 4.0, static_cast<double>(n - 2 * H), 1.0);
}

TEST(VegasAverage, InverseVarianceWeightsAndChiSquare) {
  const std::vector<VegasIteration> its = {{1.0, 0.1, 100, 0}, {1.2, 0.2, 100, 0}};
  const VegasAverage a = average_iterations(its);
  // Weights 100 and 25.
  EXPECT_NEAR(a.estimate, (100 * 1.0 + 25 * 1.2) / 125, 1e-15);
  EXPECT_NEAR(a.stderr_, std::sqrt(1 / 125.0), 1e-15);
  const double chi2 = std::pow((1.0 - a.estimate) / 0.1, 2) + std::pow((1.2 - a.estimate) / 0.2, 2);
  EXPECT_NEAR(a.chi2, chi2, 1e-12);
  EXPECT_EQ(a.dof, 1);
  EXPECT_NEAR(a.q, std::erfc(std::sqrt(chi2 / 2)), 1e-12);
}

TEST(VegasAverage, ChiSquareTailMatchesTables) {
  // Upper 5% and 1% points of chi^2 (standard tables).
  EXPECT_NEAR(chi2_upper_tail(18.307, 10), 0.05, 0.003);
  EXPECT_NEAR(chi2_upper_tail(21.666, 9), 0.01, 0.002);
  EXPECT_NEAR(chi2_upper_tail(3.841, 1), 0.05, 1e-4);
  EXPECT_NEAR(chi2_upper_tail(9.0, 9), 0.437, 0.005);
}

TEST(VegasAverage, DoubtsNameTheirReason) {
  std::vector<VegasIteration> its = {{1.0, 0.01, 100, 0}, {2.0, 0.01, 100, 0}, {1.0, 0.01, 100, 0}};
  const VegasAverage bad = average_iterations(its);
  ASSERT_EQ(vegas_doubts(bad, its).size(), 1u);
  EXPECT_NE(vegas_doubts(bad, its)[0].find("disagree"), std::string::npos);
  its = {{1.0, 0.01, 100, 0}, {1.01, 0.01, 100, 2}};
  EXPECT_NE(vegas_doubts(average_iterations(its), its)[0].find("NaN"), std::string::npos);
  its.resize(1);
  EXPECT_NE(vegas_doubts(average_iterations(its), its)[0].find("one iteration"), std::string::npos);
}

// A vegas job: `body` holds dims, bounds, integrand and any other keys.
Job vegas_job(const std::string& body, std::uint64_t samples, int seed,
              const char* precision = "double") {
  std::ostringstream s;
  s << "[[job]]\nname = \"v\"\nsampler = \"vegas\"\nsamples = " << samples << "\nseed = " << seed
    << "\nprecision = \"" << precision << "\"\n"
    << body;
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
    EXPECT_LT(e.stderr_, 1e-3 * gauss4_exact()) << p;
    EXPECT_EQ(e.batches, 5u);  // the averaged iterations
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
  EXPECT_LT(e.stderr_, 1e-3);
}

TEST(Vegas, ErrorIsHonestOverSeeds) {
  test::expect_honest_over_seeds([](int seed) { return vegas_job(kGauss4, 1 << 17, seed); },
                                 gauss4_exact());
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
  EXPECT_LT(v.stderr_ * 10, p.stderr_) << v.stderr_ << " vs plain " << p.stderr_;
}

TEST(Vegas, BitsDoNotDependOnTheWorkGroupSize) {
  const Job job = vegas_job(kGauss4, 300000, 5);
  const Estimate a = test::integrate(job, 1), b = test::integrate(job, 4),
                 c = test::integrate(job, 16);
  EXPECT_EQ(a.estimate, b.estimate);
  EXPECT_EQ(a.estimate, c.estimate);
  EXPECT_EQ(a.stderr_, b.stderr_);
  EXPECT_EQ(a.stderr_, c.stderr_);
}

TEST(Vegas, SeedsChangeTheNumbers) {
  EXPECT_NE(test::integrate(vegas_job(kGauss4, 100000, 1)).estimate,
            test::integrate(vegas_job(kGauss4, 100000, 2)).estimate);
}

TEST(Vegas, CountsNonFiniteSamplesAndDistrustsTheResult) {
  PreparedJob p =
      prepare(test::device(), test::cache(),
              vegas_job("dims = 1\nintegrand = \"x[0] < 0.001 ? NAN : x[0]\"\n", 1 << 16, 1));
  const VegasOutcome o = run_vegas(test::device(), p, {});
  EXPECT_GT(o.estimate.nonfinite, 0u);
  EXPECT_FALSE(o.reliable);
  EXPECT_TRUE(std::isfinite(o.estimate.estimate));
  EXPECT_NEAR(o.estimate.estimate, 0.5, 0.01);
}

}  // namespace
}  // namespace strata
