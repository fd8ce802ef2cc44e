// VEGAS+ on Genz's six families (A. Genz, "A package for testing multiple
// integration subroutines", 1987): at 2^22 samples it does at least as well
// as the stratified sampler on each of them from 2 to 10 dimensions, it
// falls back to the uniform map where the map does not pay, it trains the
// map on hypercube variances where f steps, and its errors are honest over
// 64 seeds on shapes unlike the peak of vegas_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "integrate/vegas_integrator.hpp"
#include "strata/config.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::job_from_toml;

// One of the families at d dimensions with sum a_i = difficulty: a_i in
// proportion to 1 .. d, u_i spread evenly over [0.2, 0.8]. (Fixed, not
// drawn: bench/genz draws fresh batteries for the figures.)
struct Genz {
  std::string family;
  int d;
  std::vector<double> a, u;
};

Genz genz(const std::string& family, int d, double difficulty) {
  Genz g{family, d, {}, {}};
  const double total = d * (d + 1) / 2.0;
  for (int i = 0; i < d; ++i) {
    g.a.push_back(difficulty * (i + 1) / total);
    g.u.push_back(0.2 + 0.6 * i / (d - 1));
  }
  return g;
}

std::string lit(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// The integrand's body in OpenCL C, as bench/genz/families.py writes it.
std::string body(const Genz& g) {
  std::ostringstream s;
  const auto dot = [&] {
    std::string t;
    for (int i = 0; i < g.d; ++i) t += (i ? " + " : "") + lit(g.a[i]) + " * x[" + std::to_string(i) + "]";
    return t;
  };
  if (g.family == "oscillatory") {
    s << "return cos(" << lit(2 * std::numbers::pi * g.u[0]) << " + " << dot() << ");";
  } else if (g.family == "product_peak") {
    s << "real p = 1;";
    for (int i = 0; i < g.d; ++i)
      s << " { real t = x[" << i << "] - " << lit(g.u[i]) << "; p *= 1 / (" << lit(1 / (g.a[i] * g.a[i]))
        << " + t * t); }";
    s << " return p;";
  } else if (g.family == "corner_peak") {
    s << "return pow(1 + " << dot() << ", (real)" << -(g.d + 1) << ");";
  } else if (g.family == "gaussian" || g.family == "continuous") {
    s << "real e = 0;";
    for (int i = 0; i < g.d; ++i) {
      s << " { real t = " << lit(g.a[i]) << " * (x[" << i << "] - " << lit(g.u[i]) << "); ";
      s << (g.family == "gaussian" ? "e += t * t; }" : "e += fabs(t); }");
    }
    s << " return exp(-e);";
  } else {
    s << "return (x[0] > " << lit(g.u[0]) << " || x[1] > " << lit(g.u[1]) << ") ? (real)0 : exp("
      << dot() << ");";
  }
  return s.str();
}

// Closed forms: each family is a product over axes, or (oscillatory, corner
// peak) a sum over the cube's corners.
double exact(const Genz& g) {
  double p = 1;
  if (g.family == "oscillatory") {
    std::complex<double> z = std::polar(1.0, 2 * std::numbers::pi * g.u[0]);
    for (double a : g.a) z *= (std::polar(1.0, a) - 1.0) / std::complex<double>(0, a);
    return z.real();
  }
  if (g.family == "corner_peak") {
    // int (1 + a.x)^-(d+1) = sum over subsets S of (-1)^|S| / (1 + a_S), over d! prod a_i
    double sum = 0;
    for (unsigned m = 0; m < (1u << g.d); ++m) {
      double as = 0;
      int bits = 0;
      for (int i = 0; i < g.d; ++i)
        if (m >> i & 1) as += g.a[i], ++bits;
      sum += (bits % 2 ? -1 : 1) / (1 + as);
    }
    for (int i = 0; i < g.d; ++i) sum /= g.a[i] * (i + 1);
    return sum;
  }
  for (int i = 0; i < g.d; ++i) {
    const double a = g.a[i], u = g.u[i];
    if (g.family == "product_peak")
      p *= a * (std::atan(a * (1 - u)) + std::atan(a * u));
    else if (g.family == "gaussian")
      p *= std::sqrt(std::numbers::pi) / (2 * a) * (std::erf(a * (1 - u)) + std::erf(a * u));
    else if (g.family == "continuous")
      p *= (2 - std::exp(-a * u) - std::exp(-a * (1 - u))) / a;
    else  // discontinuous: x_1 < u_1 and x_2 < u_2
      p *= (std::exp(a * (i < 2 ? u : 1)) - 1) / a;
  }
  return p;
}

// `points` (vegas only): the averaged samples' (VegasPoints), where the
// test is of the VEGAS+ iterations themselves; the default's otherwise.
Job genz_job(const Genz& g, const char* sampler, std::uint64_t samples, int seed,
             const char* points = nullptr) {
  std::ostringstream s;
  s << "[[job]]\nname = \"genz\"\nsampler = \"" << sampler << "\"\nsamples = " << samples
    << "\nseed = " << seed << "\ndims = " << g.d << "\nintegrand = \"\"\"\n" << body(g)
    << "\n\"\"\"\n";
  if (points) s << "points = \"" << points << "\"\n";
  return job_from_toml(s.str());
}

// The difficulties: sum a_i per family.
const std::vector<std::pair<std::string, double>> kFamilies = {
    {"oscillatory", 9}, {"product_peak", 7}, {"corner_peak", 2},
    {"gaussian", 7},    {"continuous", 8},   {"discontinuous", 4}};

TEST(VegasGenz, TheClosedFormsMatchAPlainRun) {
  // The exact values themselves, checked against plain sampling (4 sigma).
  for (const auto& [family, h] : kFamilies) {
    const Genz g = genz(family, 3, h);
    const Estimate e = test::integrate(genz_job(g, "plain", 1 << 22, 1));
    EXPECT_LT(test::z_score(e, exact(g)), 4) << family << ": " << e.estimate << " vs " << exact(g);
  }
}

TEST(VegasGenz, AtLeastAsGoodAsStratifiedOnEveryFamilyFromTwoToTenDimensions) {
  // Equal samples: vegas's variance on seed 1 is no larger than
  // stratified's, and its estimate within 4 of its sigmas. Stratified's
  // variance is the mean over seeds 1-4, since it reports one from its 16
  // batches, good only to about 35%, too loose to rank two samplers that
  // come close. The oscillatory family is the exception: no map pays on
  // it, so vegas falls back to the uniform one, where it loses the
  // warm-up's tenth of the samples and cuts hypercubes of 2 or 3 samples
  // where stratified cuts cells of one; it is held to twice stratified's
  // variance (docs/SAMPLERS.md has the figures).
  for (const auto& [family, h] : kFamilies)
    for (int d : {2, 6, 10}) {
      const Genz g = genz(family, d, h);
      const Estimate v = test::integrate(genz_job(g, "vegas", 1 << 22, 1));
      double strat = 0;
      for (int seed = 1; seed <= 4; ++seed) {
        const Estimate s = test::integrate(genz_job(g, "stratified", 1 << 22, seed));
        strat += s.standard_error * s.standard_error / 4;
      }
      EXPECT_LT(test::z_score(v, exact(g)), 4) << family << " " << d;
      EXPECT_LE(v.standard_error * v.standard_error, (family == "oscillatory" ? 2 : 1) * strat)
          << family << " in " << d << ": vegas " << v.standard_error << ", stratified "
          << std::sqrt(strat);
    }
}

TEST(VegasGenz, FallsBackToTheUniformMapWhereTheMapDoesNotPay) {
  // An oscillation along a diagonal is no product of one-axis densities:
  // the trained maps' warm-up iterations do no better than the uniform
  // one's, so the averaged iterations run on the uniform map, stratified
  // as deeply as their samples allow. A Gaussian's map pays, and is kept.
  const Genz osc = genz("oscillatory", 7, 9);
  IntegrateBuild p = prepare(test::device(), test::cache(), genz_job(osc, "vegas", 1 << 22, 1, "random"));
  const VegasOutcome o = run_vegas(test::device(), p, {});
  EXPECT_EQ(o.map, "uniform");
  EXPECT_LT(o.map_gain, kVegasUselessMap);
  EXPECT_EQ(o.hypercubes.per_axis, uniform_vegas_hypercubes(p.job.batch, 7).per_axis);
  EXPECT_EQ(o.bins, 1);  // one interval, inside which every hypercube lies
  EXPECT_LT(std::abs(o.estimate.estimate - exact(osc)) / o.estimate.standard_error, 4);
  EXPECT_TRUE(o.reliable);

  const Genz gauss = genz("gaussian", 7, 7);
  IntegrateBuild q = prepare(test::device(), test::cache(), genz_job(gauss, "vegas", 1 << 22, 1, "random"));
  const VegasOutcome k = run_vegas(test::device(), q, {});
  EXPECT_NE(k.map, "uniform");
  EXPECT_GT(k.map_gain, kVegasUselessMap);
}

TEST(VegasGenz, FindsAStepAndTrainsTheMapOnTheHypercubesThere) {
  // The discontinuous family steps down to 0 along axes 0 and 1. Trained
  // on (f J)^2, the map never gathers at the step; once the first
  // iteration has seen it, the map has as many intervals as the warm-up's
  // hypercubes per axis and trains on their variances. The same job with
  // its bins set (the default's number, which turns the search off) keeps
  // the (f J)^2 map, with several times the variance.
  const Genz disc = genz("discontinuous", 3, 4);
  const Job job = genz_job(disc, "vegas", 1 << 22, 1, "random");
  const int bins = vegas_bins(job);
  IntegrateBuild p = prepare(test::device(), test::cache(), job);
  const VegasOutcome o = run_vegas(test::device(), p, {});
  EXPECT_GE(o.step_axis, 0);
  EXPECT_LE(o.step_axis, 1);
  EXPECT_EQ(o.bins, vegas_step_bins(job, bins));
  EXPECT_LT(o.bins, bins);
  EXPECT_LT(std::abs(o.estimate.estimate - exact(disc)) / o.estimate.standard_error, 4);

  Job fixed = job;
  fixed.integral().vegas.bins = bins;
  IntegrateBuild q = prepare(test::device(), test::cache(), fixed);
  const VegasOutcome f = run_vegas(test::device(), q, {});
  EXPECT_EQ(f.step_axis, -1);
  EXPECT_EQ(f.bins, bins);
  EXPECT_GT(f.estimate.standard_error, 2 * o.estimate.standard_error)
      << "no step search " << f.estimate.standard_error << ", with it " << o.estimate.standard_error;

  // No step in a Gaussian; none looked for in 5 dimensions, where the
  // warm-up's hypercubes are too few to make a map of (kVegasStepCubes).
  for (const auto& [family, d, h] : std::vector<std::tuple<std::string, int, double>>{
           {"gaussian", 3, 7}, {"discontinuous", 5, 4}}) {
    IntegrateBuild r =
        prepare(test::device(), test::cache(), genz_job(genz(family, d, h), "vegas", 1 << 22, 1, "random"));
    const VegasOutcome k = run_vegas(test::device(), r, {});
    EXPECT_EQ(k.step_axis, -1) << family << " " << d;
    EXPECT_EQ(k.bins, vegas_bins(r.job)) << family << " " << d;
  }
}

TEST(VegasGenz, AStepsMapOnHypercubeVariancesHandsTheSamplesToNets) {
  // Trained on hypercube variances after a step, the map moves by their
  // noise (vegas_map_movement above kVegasSettledMap) while its averaged
  // iterations no longer improve: such a map is done training
  // (vegas_iterations_done_training), the probe runs, and nets through the
  // map take the rest of the samples. Steps at x0 = 0.7 and x1 = 0.3 (no dyadic
  // fractions, on which nets would be exact): on 5 of 6 seeds nets take
  // over with less than a third of the iterations' error, and no seed's
  // error is more than a quarter above theirs.
  Genz disc = genz("discontinuous", 3, 4);
  disc.u[0] = 0.7;
  disc.u[1] = 0.3;
  int took = 0;
  for (int seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    IntegrateBuild p = prepare(test::device(), test::cache(), genz_job(disc, "vegas", 1 << 22, seed));
    const VegasOutcome a = run_vegas(test::device(), p, {});
    IntegrateBuild q =
        prepare(test::device(), test::cache(), genz_job(disc, "vegas", 1 << 22, seed, "random"));
    const VegasOutcome r = run_vegas(test::device(), q, {});
    EXPECT_GE(a.step_axis, 0);
    EXPECT_GT(a.map_movement, kVegasSettledMap);
    EXPECT_GT(a.probe_samples, 0u);
    EXPECT_LT(test::z_score(a.estimate, exact(disc)), 4);
    EXPECT_LT(a.estimate.standard_error, 1.25 * r.estimate.standard_error);
    if (a.points == "sobol" && a.estimate.standard_error < r.estimate.standard_error / 3) ++took;
  }
  EXPECT_GE(took, 5);
}

TEST(VegasGenz, ErrorsAreHonestOverSixtyFourSeeds) {
  // A discontinuity (with too few samples to look for its step, with
  // enough, and with enough for nets to take over), a corner peak and an oscillation (which falls back to the
  // uniform map): the spread over 64 seeds matches the reported sigma.
  // At 2^22 nets take the step's samples on most seeds and leave them to
  // the iterations on the others, with ten times the sigma: a mixture,
  // judged by its z^2 alone (test::expect_honest_over_seeds).
  for (const auto& [family, d, h, n] : std::vector<std::tuple<std::string, int, double, int>>{
           {"discontinuous", 3, 4, 1 << 17},
           {"discontinuous", 3, 4, 1 << 20},
           {"discontinuous", 3, 4, 1 << 22},
           {"corner_peak", 5, 2, 1 << 17},
           {"oscillatory", 6, 9, 1 << 17}}) {
    SCOPED_TRACE(family + " at " + std::to_string(n));
    const Genz g = genz(family, d, h);
    test::expect_honest_over_seeds([&](int seed) { return genz_job(g, "vegas", n, seed); },
                                   exact(g), 64, n == 1 << 22);
  }
}

}  // namespace
}  // namespace strata
