// A vegas job's averaged samples as Sobol' nets (VegasPoints): the probe
// takes them where they gain, none runs where the map still moves, the
// samples add up to the job's, the errors are honest over seeds, and the
// bits do not depend on the work-group size.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>

#include "integrate/vegas.hpp"
#include "integrate/vegas_integrator.hpp"
#include "strata/config.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::z_score;

Job vegas_job(const std::string& body, std::uint64_t samples, int seed) {
  std::ostringstream s;
  s << "[[job]]\nname = \"v\"\nsampler = \"vegas\"\nsamples = " << samples << "\nseed = " << seed
    << "\n"
    << body;
  return test::job_from_toml(s.str());
}

VegasOutcome run(const Job& job) {
  IntegrateBuild p = prepare(test::device(), test::cache(), job);
  return run_vegas(test::device(), p, {});
}

// Genz's oscillatory family in 4 dimensions: smooth, and no better for a
// map than for the uniform one.
const double kA[] = {1.1, 2.3, 0.7, 1.9};
const char* kOscillatory = R"toml(dims = 4
integrand = "cos(2 * M_PI * 0.3 + 1.1 * x[0] + 2.3 * x[1] + 0.7 * x[2] + 1.9 * x[3])"
)toml";

// Re[e^{i 2 pi u} prod_j (e^{i a_j} - 1) / (i a_j)]
double oscillatory_exact() {
  using C = std::complex<double>;
  C z = std::exp(C(0, 2 * std::numbers::pi * 0.3));
  for (double a : kA) z *= (std::exp(C(0, a)) - 1.0) / C(0, a);
  return z.real();
}

// A 4-d Gaussian peak of width 0.05 per axis, which the map flattens.
const char* kPeak = R"toml(dims = 4
integrand = "real s = 0; for (int i = 0; i < DIMS; ++i) { real d = x[i] - 0.4; s += d * d; } return exp(-s * 200);"
)toml";

double peak_exact() {
  const double a = std::sqrt(200.0);
  return std::pow(std::sqrt(std::numbers::pi) / (2 * a) * (std::erf(a * 0.6) + std::erf(a * 0.4)),
                  4);
}

TEST(VegasNets, ASmoothIntegrandTakesNetsAndGainsTenfold) {
  const Job job = vegas_job(kOscillatory, 1 << 20, 1);
  const VegasOutcome o = run(job);
  ASSERT_EQ(o.points, "sobol");
  EXPECT_GT(o.net_gain, kVegasNetsMargin);
  EXPECT_TRUE(o.reliable) << (o.doubts.empty() ? "" : o.doubts[0]);
  EXPECT_LT(z_score(o.estimate, oscillatory_exact()), 4);
  // The samples add up: warm-up, probe, then nets of the averaged ones.
  const VegasSettings& v = job.integral().vegas;
  // (The warm-up fell back to the uniform map, so the probe ran half its
  // samples, and the nets have the rest.)
  EXPECT_EQ(o.map, "uniform");
  EXPECT_EQ(o.probe_samples, v.probe_samples / 2);
  EXPECT_EQ(o.nets.count + 1, o.estimate.batches);
  EXPECT_GE(o.nets.count, kVegasNets);
  // The first averaged iteration, which the probe was set against, and
  // the nets after it.
  EXPECT_EQ(o.iterations.size(), static_cast<std::size_t>(v.warmup + 1));
  EXPECT_EQ(o.estimate.used, o.nets.samples() + job.batch);
  const std::uint64_t left = job.batch * (v.iterations - 1) + v.probe_samples - o.probe_samples;
  EXPECT_LE(o.nets.samples(), left);
  EXPECT_GT(o.nets.samples() + o.nets.net, left);  // less than one net is left over
  EXPECT_EQ(v.warmup * v.warmup_samples + v.probe_samples + job.batch * v.iterations, job.samples);
  // Against the VEGAS+ iterations of the same job.
  Job random = job;
  random.integral().vegas.points = VegasPoints::Random;
  random.split_vegas();
  const VegasOutcome r = run(random);
  ASSERT_EQ(r.points, "random");
  EXPECT_GT(r.estimate.standard_error, 10 * o.estimate.standard_error)
      << r.estimate.standard_error << " vs nets " << o.estimate.standard_error;
}

// A 10-d peak of width 0.02 per axis, whose map needs more refinements
// than the default warm-up's 5.
const char* kNarrow = R"toml(dims = 10
integrand = "real s = 0; for (int i = 0; i < DIMS; ++i) { real d = x[i] - 0.45; s += d * d; } return exp(-s / (2 * 0.02 * 0.02));"
)toml";

double narrow_exact() {
  const double w = 0.02, a = w * std::sqrt(2.0);
  return std::pow(
      w * std::sqrt(2 * std::numbers::pi) / 2 * (std::erf(0.55 / a) + std::erf(0.45 / a)), 10);
}

TEST(VegasNets, AMapThatStillMovesKeepsTheIterations) {
  // With the warm-up held to its 5 iterations, the refinement after the
  // first averaged iteration still moves the narrow peak's map
  // (vegas_map_movement), and nets would freeze it.
  const VegasOutcome o =
      run(vegas_job(std::string(kNarrow) + "max_warmup_fraction = 0\n", 1 << 22, 1));
  EXPECT_EQ(o.warmup, 5);
  EXPECT_GT(o.map_movement, kVegasSettledMap);
  EXPECT_EQ(o.points, "random");
  EXPECT_EQ(o.probe_samples, 0u);
  EXPECT_LT(z_score(o.estimate, narrow_exact()), 4);
}

TEST(VegasNets, TheWarmUpGoesOnWhileTheMapMoves) {
  // By default the narrow peak's warm-up goes on until its map settles
  // (vegas_warmup_goes_on), out of the averaged samples; on every seed its
  // error is less than a third of the 5-iteration warm-up's.
  for (int seed = 1; seed <= 3; ++seed) {
    const Job job = vegas_job(kNarrow, 1 << 22, seed);
    const VegasOutcome o = run(job);
    const auto& v = job.integral().vegas;
    EXPECT_GT(o.warmup, v.warmup) << "seed " << seed;
    EXPECT_LE(o.warmup, kVegasLongestWarmup * v.warmup);
    EXPECT_LE(static_cast<double>(o.warmup * v.warmup_samples),
              v.max_warmup_fraction * static_cast<double>(job.samples));
    EXPECT_EQ(o.per_iteration, vegas_averaged_samples(job, o.warmup));
    ASSERT_GE(o.iterations.size(), static_cast<std::size_t>(o.warmup) + 1);
    for (int i = 0; i < o.warmup; ++i) EXPECT_EQ(o.iterations[i].samples, v.warmup_samples);
    EXPECT_EQ(o.iterations[o.warmup].samples, o.per_iteration);
    // The samples drawn: never more than the job's, short of them by less
    // than an iteration's rounding (and the probe, where none ran).
    std::uint64_t drawn = o.probe_samples + o.nets.samples();
    for (const auto& it : o.iterations) drawn += it.samples;
    EXPECT_LE(drawn, job.samples);
    EXPECT_GT(drawn + static_cast<std::uint64_t>(v.iterations) + v.probe_samples + o.nets.net,
              job.samples);
    EXPECT_LT(z_score(o.estimate, narrow_exact()), 4) << "seed " << seed;

    Job held = job;
    held.integral().vegas.max_warmup_fraction = 0;
    const VegasOutcome h = run(held);
    EXPECT_EQ(h.warmup, v.warmup);
    EXPECT_GT(h.estimate.standard_error, 3 * o.estimate.standard_error)
        << "seed " << seed << ": held " << h.estimate.standard_error << ", going on "
        << o.estimate.standard_error;
  }
}

TEST(VegasNets, ErrorIsHonestOverSeeds) {
  // Nets on the uniform map, as the probe takes them here on most seeds
  // (not all: a seed whose probe keeps the iterations would mix two
  // estimators, whose spread no one sigma describes).
  const std::string body = std::string(kOscillatory) + "points = \"sobol\"\nwarmup = 0\n";
  test::expect_honest_over_seeds([&](int seed) { return vegas_job(body, 1 << 19, seed); },
                                 oscillatory_exact(), 64);
}

TEST(VegasNets, NetsThroughTheTrainedMapAreHonestOverSeeds) {
  const std::string body = std::string(kPeak) + "points = \"sobol\"\n";
  const VegasOutcome o = run(vegas_job(body, 1 << 19, 1));
  ASSERT_EQ(o.points, "sobol");
  EXPECT_EQ(o.net_map, "adaptive");
  EXPECT_EQ(o.probe_samples, 0u);  // chosen, not probed
  test::expect_honest_over_seeds([&](int seed) { return vegas_job(body, 1 << 19, seed); },
                                 peak_exact(), 64);
}

TEST(VegasNets, WithNoWarmUpTheNetsAreOnTheUniformMap) {
  const VegasOutcome o =
      run(vegas_job(std::string(kOscillatory) + "points = \"sobol\"\nwarmup = 0\n", 1 << 18, 3));
  ASSERT_EQ(o.points, "sobol");
  EXPECT_EQ(o.net_map, "uniform");
  EXPECT_TRUE(o.reliable);
  EXPECT_LT(z_score(o.estimate, oscillatory_exact()), 4);
}

TEST(VegasNets, BitsDoNotDependOnTheWorkGroupSize) {
  // Probed nets on the uniform map, and nets through the trained one.
  for (const std::string& body :
       {std::string(kOscillatory), kPeak + std::string("points = \"sobol\"\n")}) {
    const Job job = vegas_job(body, 1 << 19, 5);
    ASSERT_EQ(run(job).points, "sobol");
    const Estimate a = test::integrate(job, 1), b = test::integrate(job, 4),
                   c = test::integrate(job, 16);
    EXPECT_EQ(a.estimate, b.estimate);
    EXPECT_EQ(a.estimate, c.estimate);
    EXPECT_EQ(a.standard_error, b.standard_error);
    EXPECT_EQ(a.standard_error, c.standard_error);
  }
}

}  // namespace
}  // namespace strata
