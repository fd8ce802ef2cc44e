// VEGAS+ on the host: the map, the hypercube allocation, the iteration
// average and its doubts, and the keys of a vegas job.
#include "integrate/vegas.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

#include "config_support.hpp"
#include "integrate/vegas_integrator.hpp"  // vegas_bins: host maths
#include "strata/config.hpp"

namespace strata {
namespace {

const char* kHead = "[[job]]\nname = \"v\"\ndims = 2\nintegrand = \"x[0]\"\nsamples = 100000\n";

// x for y, and the Jacobian, on m's packed map, as kernels/vegas.cl maps a
// sample.
double map_packed(const VegasMap& m, const double* y, double* x) {
  const std::vector<std::uint64_t> p = m.packed();
  const int bins = m.bins();
  double jac = 1;
  for (int d = 0; d < m.dims(); ++d) {
    const double t = y[d] * bins;
    const int i = std::min(static_cast<int>(t), bins - 1);
    const std::uint64_t g = p[static_cast<std::size_t>(d) * bins + i];
    const double lo = static_cast<double>(g & 0xffffffffu) * kVegasEdgeUnit,
                 w = static_cast<double>(g >> 32) * kVegasEdgeUnit;
    x[d] = lo + w * (t - i);
    jac *= w * bins;
  }
  return jac;
}

TEST(VegasMap, StartsAsTheIdentity) {
  VegasMap m(3, 16);
  const double y[3] = {0.1, 0.55, 0.999};
  double x[3];
  EXPECT_DOUBLE_EQ(map_packed(m, y, x), 1.0);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(x[d], y[d], 1e-15);
}

TEST(VegasMap, PackedMapIsContinuousAndCoversTheAxis) {
  const int B = 64;
  VegasMap m(2, B);
  // A sharp peak on axis 0 squeezes intervals far below the packed unit.
  std::vector<double> hist(2 * B, 1e-300);
  hist[10] = 1;
  for (int i = 0; i < 12; ++i) m.refine(hist, 1.0);
  const std::vector<std::uint64_t> p = m.packed();
  ASSERT_EQ(p.size(), 2u * B);
  for (int d = 0; d < 2; ++d) {
    std::uint64_t next = 0;
    for (int i = 0; i < B; ++i) {
      const std::uint64_t g = p[d * B + i];
      EXPECT_EQ(g & 0xffffffffu, next) << "axis " << d << " interval " << i;
      next = (g & 0xffffffffu) + (g >> 32);
      // Each edge within half a unit of the unpacked one.
      EXPECT_NEAR(static_cast<double>(next) * kVegasEdgeUnit, m.edge(d, i + 1), kVegasEdgeUnit);
    }
    EXPECT_EQ(next, std::uint64_t{1} << 31);
  }
  // The Jacobian is the packed interval's width times B.
  const double y[2] = {10.5 / B, 0.5};
  double x[2];
  const double jac = map_packed(m, y, x);
  const std::uint64_t g0 = p[10], g1 = p[B + 32];
  EXPECT_DOUBLE_EQ(jac, static_cast<double>(g0 >> 32) * kVegasEdgeUnit * B *
                            static_cast<double>(g1 >> 32) * kVegasEdgeUnit * B);
  EXPECT_GE(x[0], m.edge(0, 10) - kVegasEdgeUnit);
  EXPECT_LE(x[0], m.edge(0, 11) + kVegasEdgeUnit);
}

TEST(VegasLayout, SortsByCountAndCoversEveryHypercubeOnce) {
  // Counts 2 .. 40 in a fixed scramble, and two large ones.
  const int W = 8;
  std::vector<std::uint32_t> count(1000);
  for (std::size_t h = 0; h < count.size(); ++h) count[h] = 2 + (h * 7919) % 39;
  count[17] = 900;
  count[600] = 300;
  std::uint64_t n = 0;
  for (auto c : count) n += c;
  const VegasLayout L = vegas_layout(count, W, 4096);

  ASSERT_EQ(L.order.size(), count.size());
  std::vector<int> seen(count.size(), 0);
  for (std::size_t q = 0; q < L.order.size(); ++q) {
    ++seen[L.order[q]];
    if (q > 0) {
      const auto a = count[L.order[q - 1]], b = count[L.order[q]];
      EXPECT_TRUE(a > b || (a == b && L.order[q - 1] < L.order[q])) << "position " << q;
    }
  }
  for (int s : seen) EXPECT_EQ(s, 1);
  EXPECT_EQ(L.order[0], 17u);
  EXPECT_EQ(L.order[1], 600u);

  // Groups tile the order: one position when alone, else W (or to the end).
  std::size_t next = 0;
  int alone = 0;
  for (auto g : L.groups) {
    const std::size_t q = g & 0x7fffffffu;
    EXPECT_EQ(q, next);
    if (g >> 31) {
      ++alone;
      EXPECT_GE(count[L.order[q]], 2u * W);
      next = q + 1;
    } else {
      next = std::min(count.size(), q + W);
    }
  }
  EXPECT_EQ(next, count.size());
  // The two large ones are alone (900 in a group with seven of at most 40
  // would idle most lanes); groups of near-equal counts are not.
  EXPECT_EQ(L.groups[0], 0x80000000u);
  EXPECT_EQ(L.groups[1], 0x80000001u);
  EXPECT_LT(alone, 10);

  // Parts are whole groups of at least 4096 samples but the last, in order.
  ASSERT_GE(L.part_first.size(), 2u);
  EXPECT_EQ(L.part_first.front(), 0u);
  EXPECT_EQ(L.part_first.back(), L.groups.size());
  std::uint64_t total = 0;
  for (std::size_t p = 0; p + 1 < L.part_first.size(); ++p) {
    std::uint64_t in = 0;
    for (auto g = L.part_first[p]; g < L.part_first[p + 1]; ++g) {
      const std::size_t q = L.groups[g] & 0x7fffffffu;
      const std::size_t end = L.groups[g] >> 31 ? q + 1 : std::min(count.size(), q + W);
      for (std::size_t i = q; i < end; ++i) in += count[L.order[i]];
    }
    if (p + 2 < L.part_first.size()) EXPECT_GE(in, 4096u) << "part " << p;
    total += in;
  }
  EXPECT_EQ(total, n);
}

TEST(VegasMap, RefineMovesIntervalsToTheWeight) {
  const int B = 50;
  VegasMap m(2, B);
  // Axis 0: all the weight in [0.2, 0.3); axis 1: none at all.
  std::vector<double> hist(2 * B, 0.0);
  for (int i = 10; i < 15; ++i) hist[i] = 1.0;
  m.refine(hist, 1.0);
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

TEST(VegasMap, NoIntervalGrowsFarBeyondTheRatioToItsNeighbour) {
  // f ends at x = 0.3 on axis 0, and an interval's samples (here, one at
  // its middle) miss what of it lies on the near side: refined on that,
  // the map would put every interval but the last left of 0.3, 10^-3 wide
  // each, and leave the last 0.7 wide, with its sliver of f.
  const int B = 400;
  VegasMap m(1, B);
  for (int it = 0; it < 6; ++it) {
    std::vector<double> h(B, 0.0);
    for (int i = 0; i < B; ++i) {
      const double lo = m.edge(0, i), hi = m.edge(0, i + 1);
      h[i] = (lo + hi) / 2 < 0.3 ? 1.0 : 0.0;
    }
    m.refine(h, 1.0);
    double most = 0;
    int beyond = 0;
    for (int i = 0; i < B; ++i) {
      beyond += m.edge(0, i) >= 0.3;
      if (i + 1 < B) {
        const double w = m.edge(0, i + 1) - m.edge(0, i), v = m.edge(0, i + 2) - m.edge(0, i + 1);
        most = std::max(most, std::max(w, v) / std::min(w, v));
      }
    }
    EXPECT_LE(most, 1.05 * kVegasMaxWidthRatio) << "round " << it;
    EXPECT_GE(beyond, 2) << "round " << it;  // the zero is cut into several
    EXPECT_EQ(m.edge(0, 0), 0.0);
    EXPECT_EQ(m.edge(0, B), 1.0);
  }
}

TEST(VegasMap, BlendKeepsAShareOfTheOldEdgesInOrder) {
  VegasMap old(1, 40), m(1, 40);
  std::vector<double> hist(40, 1.0);
  for (int i = 0; i < 40; ++i) hist[i] = 1.0 + i * i;
  m.refine(hist, 1.0);
  const VegasMap refined = m;
  m.blend(old, 0.3);
  EXPECT_EQ(m.edge(0, 0), 0.0);
  EXPECT_EQ(m.edge(0, 40), 1.0);
  for (int i = 0; i < 40; ++i) {
    EXPECT_NEAR(m.edge(0, i), 0.7 * refined.edge(0, i) + 0.3 * i / 40.0, 1e-15);
    EXPECT_LT(m.edge(0, i), m.edge(0, i + 1));
  }
}

// Training data on a uniform map of B intervals: per interval, the sum of
// f(x)^2 at n evenly spread points (one row per axis, all alike).
std::vector<double> uniform_training(int dims, int B, int n,
                                     const std::function<double(double)>& f) {
  std::vector<double> h(static_cast<std::size_t>(dims) * B, 0.0);
  for (int d = 0; d < dims; ++d)
    for (int i = 0; i < B; ++i)
      for (int k = 0; k < n; ++k) {
        const double v = f((i + (k + 0.5) / n) / B);
        h[static_cast<std::size_t>(d) * B + i] += v * v;
      }
  return h;
}

TEST(VegasStep, FoundWhereFDropsToNothingAtAnEdge) {
  // exp(2 x) up to 0.55 and nothing beyond: a step, on every axis alike.
  const auto step = [](double x) { return x < 0.55 ? std::exp(2 * x) : 0.0; };
  EXPECT_EQ(vegas_step_axis(uniform_training(3, 216, 8, step), 3, 216), 0);
  // Only on axis 2: the others smooth.
  std::vector<double> h = uniform_training(3, 216, 8, [](double x) { return 1 + x; });
  const std::vector<double> s = uniform_training(1, 216, 8, step);
  std::copy(s.begin(), s.end(), h.begin() + 2 * 216);
  EXPECT_EQ(vegas_step_axis(h, 3, 216), 2);
  // A step up (nothing, then f) is a step too.
  EXPECT_EQ(vegas_step_axis(
                uniform_training(1, 216, 8, [](double x) { return x < 0.3 ? 0.0 : 1.0; }), 1, 216),
            0);
}

TEST(VegasStep, NotFoundOnSmoothPeaksOrTheLuckySamplesOfANarrowOne) {
  // A Gaussian of width 0.02 falls steeply, but never by 10^3 in one
  // interval of 216 where it carries weight.
  const auto peak = [](double x) { return std::exp(-(x - 0.4) * (x - 0.4) / (2 * 0.02 * 0.02)); };
  EXPECT_EQ(vegas_step_axis(uniform_training(2, 216, 8, peak), 2, 216), -1);
  EXPECT_EQ(vegas_step_axis(
                uniform_training(1, 216, 8, [](double x) { return 1 + std::sin(9 * x); }), 1, 216),
            -1);
  // A peak that few samples hit: intervals of one lucky sample each, of
  // unequal weights, between ones of none.
  std::vector<double> lucky(216, 0.0);
  const double hits[] = {3.0, 40.0, 0.5, 7.0, 12.0};
  for (int k = 0; k < 5; ++k) lucky[100 + k] = hits[k];
  EXPECT_EQ(vegas_step_axis(lucky, 1, 216), -1);
  // Nothing seen at all.
  EXPECT_EQ(vegas_step_axis(std::vector<double>(216, 0.0), 1, 216), -1);
}

TEST(VegasMap, FlatWeightKeepsEvenIntervals) {
  VegasMap m(1, 32);
  m.refine(std::vector<double>(32, 3.0), 0.5);
  for (int i = 0; i <= 32; ++i) EXPECT_NEAR(m.edge(0, i), i / 32.0, 1e-12);
}

TEST(VegasHypercubes, AsManyHypercubesAsTwoSamplesEachAllowCommensurateWithTheMap) {
  EXPECT_EQ(most_vegas_per_axis(1000, 2), 22);  // 484 <= 500 < 529
  EXPECT_EQ(most_vegas_per_axis(754974, 8), 4);
  EXPECT_EQ(most_vegas_per_axis(100, 20), 1);
  // Not 2 per axis on all 20: 2 on as many axes as keep 2 samples each.
  EXPECT_EQ(plan_vegas_hypercubes(100, 20, 256).hypercubes, 32u);
  EXPECT_EQ(plan_vegas_hypercubes(100, 20, 256).axes, 5);
  EXPECT_EQ(plan_vegas_hypercubes(1u << 30, 100, 256).hypercubes, kMaxVegasHypercubes);
  EXPECT_EQ(plan_vegas_hypercubes(754974, 8, 256).axes, 8);
  // Fewer strata than intervals: strata made of whole intervals; more:
  // intervals cut into equal strata.
  EXPECT_EQ(plan_vegas_hypercubes(1000, 2, 256).per_axis, 16);
  EXPECT_EQ(plan_vegas_hypercubes(1000, 2, 256).hypercubes, 256u);
  EXPECT_EQ(plan_vegas_hypercubes(1000, 2, 7).per_axis, 21);

  EXPECT_EQ(plan_vegas_hypercubes(754974, 2, 204).per_axis, 612);
  EXPECT_EQ(plan_vegas_hypercubes(std::uint64_t{1} << 30, 1, 256).hypercubes, kMaxVegasHypercubes);
  // The default map: 256 intervals (160 in 8 dimensions), or a multiple of
  // the strata below it, or a divisor of them near it.
  EXPECT_EQ(vegas_bins_target(5), 256);
  EXPECT_EQ(vegas_bins_target(8), 160);
  EXPECT_EQ(default_vegas_bins(754974, 8), 160);  // 40 to each of 4 strata
  EXPECT_EQ(default_vegas_bins(754974, 5), 247);  // 19 to each of 13
  EXPECT_EQ(default_vegas_bins(1000, 2), 242);    // 22 * 11
  EXPECT_EQ(default_vegas_bins(754974, 2), 204);  // 612 = 3 * 204
  for (std::uint64_t n : {1000ull, 50000ull, 754974ull, 1ull << 24})
    for (int d : {1, 2, 3, 5, 8}) {
      const int b = default_vegas_bins(n, d);
      const int m = plan_vegas_hypercubes(n, d, b).per_axis;
      EXPECT_TRUE(m % b == 0 || b % m == 0) << n << " " << d;
    }
}

TEST(VegasHypercubes, TheUniformMapStratifiesAsDeeplyAsTheSamplesAllow) {
  // 6 hypercubes per axis fit 754974 samples in 7 dimensions; a map of 160
  // intervals would keep 5 (its largest divisor below 6).
  EXPECT_EQ(plan_vegas_hypercubes(754974, 7, 160).per_axis, 5);
  EXPECT_EQ(uniform_vegas_hypercubes(754974, 7).per_axis, 6);
  EXPECT_EQ(uniform_vegas_hypercubes(754974, 7).hypercubes, 279936u);
  EXPECT_EQ(uniform_vegas_hypercubes(754974, 2).per_axis, most_vegas_per_axis(754974, 2));
  EXPECT_EQ(uniform_vegas_hypercubes(100, 20).hypercubes, 32u);  // 2 on 5 axes, as before
}

TEST(VegasHypercubes, DefaultBinsFitTheSmallestIteration) {
  Job j;
  j.sampler = Sampler::Vegas;
  j.integral().dims = 2;
  j.integral().lower = {0, 0};
  j.integral().upper = {1, 1};
  j.integral().vegas.points = VegasPoints::Random;  // no probe out of the averaged samples
  j.samples = 16384;
  j.split_vegas();  // warm-up iterations of 327, averaged ones of 2949
  const int b = vegas_bins(j);
  EXPECT_LE(b, 327 / 2);
  const int m = most_vegas_per_axis(j.batch, 2);  // 38
  EXPECT_EQ(b % m, 0) << b << " intervals, " << m << " strata";
  j.samples = 1 << 22;
  j.split_vegas();
  // Warm-up iterations of 83886 allow 204 hypercubes per axis, the
  // averaged ones 974: deep enough that each interval is one warm-up
  // hypercube, which the averaged iterations cut in 5.
  const int bw = vegas_bins(j);
  EXPECT_EQ(bw, deep_vegas_bins(204, 974));
  EXPECT_EQ(bw, 194);
  EXPECT_EQ(plan_vegas_hypercubes(j.integral().vegas.warmup_samples, 2, bw).per_axis, bw);
  EXPECT_EQ(plan_vegas_hypercubes(j.batch, 2, bw).per_axis, 5 * bw);
}

TEST(VegasHypercubes, DeepBinsCutIntoWholeHypercubesOfBoth) {
  for (int mw : {64, 100, 204, 255, 256, 700, 5000})
    for (int m : {mw, 2 * mw + 1, 3 * mw - 1, 10 * mw}) {
      const int b = deep_vegas_bins(mw, m);
      EXPECT_LE(b, std::min(mw, kDefaultVegasBins)) << mw << " " << m;
      EXPECT_GE(2 * b, std::min(mw, kDefaultVegasBins)) << mw << " " << m;
      // Commensurate, and the averaged iterations lose under 1% per axis
      // against the best b of the range.
      EXPECT_EQ(plan_vegas_hypercubes(2ull * m * m, 2, b).per_axis % b, 0);
      int best = 0;
      for (int c = std::min(mw, kDefaultVegasBins) / 2; c <= std::min(mw, kDefaultVegasBins); ++c)
        best = std::max(best, c * (m / c));
      EXPECT_GE(100.0 * b * (m / b), 99.0 * best) << mw << " " << m;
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
  EXPECT_NEAR(a.standard_error, std::sqrt(1 / 125.0), 1e-15);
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

TEST(VegasAverage, AnErrorThatStandsOutIsJudgedAfterTheMapSettles) {
  // Errors of alike iterations: only the spread's doubt can be raised.
  auto doubts = [](const std::vector<double>& err) {
    std::vector<VegasIteration> its;
    for (double e : err) its.push_back({1.0, e, 100, 0});
    return vegas_doubts(average_iterations(its), its);
  };
  // One iteration that drew a rare large value: flagged, also as the last
  // of two.
  ASSERT_EQ(doubts({1, 10, 1, 1, 1}).size(), 1u);
  EXPECT_NE(doubts({1, 10, 1, 1, 1})[0].find("median iteration"), std::string::npos);
  EXPECT_EQ(doubts({1, 1, 1, 1, 6}).size(), 1u);
  EXPECT_EQ(doubts({1, 6}).size(), 1u);
  // A map still converging (each error more than halves): not flagged, as
  // a narrow 8-d peak's first averaged iterations (configs/vegas.toml).
  EXPECT_TRUE(doubts({7.6, 2.4, 1.2, 0.8, 0.6}).empty());
  EXPECT_TRUE(doubts({1, 1, 1, 1, 1}).empty());
  // Nor a first iteration alone whose error stands out, which a converging
  // map cannot be told from.
  EXPECT_TRUE(doubts({10, 1, 1, 1, 1}).empty());
  // After the converging ones, the rest are judged.
  EXPECT_EQ(doubts({8, 3, 1, 9, 1, 1}).size(), 1u);
}

VegasIteration iteration(double estimate, double error) {
  VegasIteration i;
  i.estimate = estimate;
  i.standard_error = error;
  i.samples = 1000;
  return i;
}

TEST(VegasMapRule, AnErrorThatGrowsOnAnAgreeingEstimateMadeTheMapWorse) {
  const VegasIteration before = iteration(1.0, 0.010);
  EXPECT_TRUE(vegas_map_got_worse(before, iteration(1.001, 0.011)));
  EXPECT_FALSE(vegas_map_got_worse(before, iteration(1.001, 0.0104)));  // within 5%
  EXPECT_FALSE(vegas_map_got_worse(before, iteration(1.001, 0.009)));   // better
  // Twice the error, or an estimate that moved: something was found.
  EXPECT_FALSE(vegas_map_got_worse(before, iteration(1.001, 0.021)));
  EXPECT_FALSE(vegas_map_got_worse(before, iteration(1.06, 0.011)));
}

TEST(VegasMapRule, AMapThatNeverGainsOnTheUniformOneDoesNotPay) {
  const VegasIteration first = iteration(1.0, 0.010);
  EXPECT_TRUE(vegas_map_useless(first, {iteration(1.001, 0.0095), iteration(0.999, 0.0105)}));
  // One trained iteration with 1.5 times less variance: the map pays.
  EXPECT_FALSE(vegas_map_useless(first, {iteration(1.0, 0.0105), iteration(1.0, 0.0081)}));
  // One with 1.5 times more (a peak the uniform map missed), or an estimate
  // that moved: not to be undone.
  EXPECT_FALSE(vegas_map_useless(first, {iteration(1.0, 0.0123), iteration(1.0, 0.0100)}));
  EXPECT_FALSE(vegas_map_useless(first, {iteration(1.05, 0.0100)}));
  // Nothing to judge by.
  EXPECT_FALSE(vegas_map_useless(first, {}));
  EXPECT_FALSE(vegas_map_useless(iteration(1.0, 0.0), {iteration(1.0, 0.0)}));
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
  // Some iterations with no variance at all (they saw nothing) and some
  // with: the 0 +- 0 they would give is not to be trusted.
  its = {{0.0, 0.0, 100, 0}, {0.0, 0.0, 100, 0}, {1e-5, 1e-6, 100, 0}};
  const auto some = vegas_doubts(average_iterations(its), its);
  ASSERT_EQ(some.size(), 1u);
  EXPECT_NE(some[0].find("no variance"), std::string::npos);
  // All exact and agreeing (a constant integrand) is fine.
  its = {{2.0, 0.0, 100, 0}, {2.0, 0.0, 100, 0}};
  EXPECT_TRUE(vegas_doubts(average_iterations(its), its).empty());
}

TEST(VegasNets, PlannedAsWholePowerOfTwoNets) {
  const VegasNets a = plan_vegas_nets(1000000, 16);
  EXPECT_EQ(a.net, 32768u);  // the largest power of two with 16 in 10^6
  EXPECT_EQ(a.count, 30u);
  EXPECT_LE(a.samples(), 1000000u);
  EXPECT_EQ(plan_vegas_nets(16 * 1024, 16).net, 1024u);
  EXPECT_EQ(plan_vegas_nets(16 * 1024 - 1, 16).count, 0u);  // nets below kMinVegasNet
  EXPECT_EQ(plan_vegas_nets(1 << 20, 0).count, 0u);
}

TEST(VegasNets, MapMovementIsTheTotalVariationOfTheDensities) {
  const VegasMap u(2, 2);
  VegasMap m = u;
  // Three quarters of the weight in [0, 1/2): the middle edge moves to 1/3,
  // the density to 3/2 below it and 3/4 above, 1/6 from the uniform one's.
  m.rebin_axis(0, {3, 1});
  ASSERT_NEAR(m.edge(0, 1), 1.0 / 3, 1e-12);
  EXPECT_NEAR(vegas_map_movement(u, m), 1.0 / 6, 1e-12);
  EXPECT_NEAR(vegas_map_movement(m, u), 1.0 / 6, 1e-12);
  EXPECT_NEAR(vegas_map_movement(VegasMap(2, 1), m), 1.0 / 6, 1e-12);  // any intervals
  EXPECT_EQ(vegas_map_movement(u, u), 0);
  EXPECT_EQ(vegas_map_movement(m, m), 0);
}

TEST(VegasNets, TheProbeTakesNetsOnlyWhenTheyAgreeAndGainByTheMargin) {
  // The first averaged iteration: 1 +- 0.01 from 10^4 samples, a variance
  // per sample of 1; nets of 10^4 samples in all.
  const VegasIteration last{1.0, 0.01, 10000, 0};
  EXPECT_NEAR(vegas_net_gain(last, 10000, 1.0, 0.001, 10000), 100, 1e-9);
  EXPECT_NEAR(vegas_net_gain(last, 10000, 1.0, 0.001, 2500), 400, 1e-9);
  // A gain below kVegasNetsMargin does not pay for the nets' fewer degrees
  // of freedom.
  EXPECT_EQ(vegas_net_gain(last, 10000, 1.0, 0.0051, 10000), 0);
  EXPECT_GT(vegas_net_gain(last, 10000, 1.0, 0.0049, 10000), kVegasNetsMargin);
  // Nets that disagree with the iteration (they missed what the map found)
  // are not taken, however small their error.
  EXPECT_EQ(vegas_net_gain(last, 10000, 0.95, 1e-5, 10000), 0);
  EXPECT_GT(vegas_net_gain(last, 10000, 0.975, 1e-5, 10000), 0);  // 2.5 sigma
  // Nothing to compare with.
  EXPECT_EQ(vegas_net_gain({1.0, 0.0, 10000, 0}, 10000, 1.0, 0.001, 10000), 0);
  EXPECT_EQ(vegas_net_gain(last, 10000, 1.0, NAN, 10000), 0);
}

TEST(VegasNets, TheIterationsAreDoneTrainingWhereTheMapSettlesFreezesOrStopsImproving) {
  const std::vector<VegasIteration> one{{1.0, 0.01, 10000, 0}};
  const std::vector<VegasIteration> better{{1.0, 0.02, 10000, 0}, {1.0, 0.01, 10000, 0}};
  const std::vector<VegasIteration> worse{{1.0, 0.01, 10000, 0}, {1.0, 0.011, 10000, 0}};
  EXPECT_TRUE(vegas_iterations_done_training(kVegasSettledMap, false, false, one));
  EXPECT_TRUE(vegas_iterations_done_training(0.2, true, false, one));  // frozen
  // Trained on hypercube variances: moved by their noise, done however far.
  EXPECT_TRUE(vegas_iterations_done_training(0.2, false, true, one));
  EXPECT_TRUE(vegas_iterations_done_training(0.2, false, true, better));
  // Still moving: done only once an iteration fails to improve on the last.
  EXPECT_FALSE(vegas_iterations_done_training(0.2, false, false, one));
  EXPECT_FALSE(vegas_iterations_done_training(0.2, false, false, better));
  EXPECT_TRUE(vegas_iterations_done_training(0.2, false, false, worse));
  EXPECT_TRUE(vegas_iterations_done_training(0.2, false, false, {{1.0, 0.01, 10000, 0}, {1.0, 0.01, 10000, 0}}));
  EXPECT_TRUE(vegas_iterations_done_training(0.2, false, false, {{1.0, 0.01, 10000, 0}, {1.0, NAN, 10000, 0}}));
}

TEST(VegasNets, DoubtsNameTheirReason) {
  const VegasIteration last{1.0, 0.01, 10000, 0};
  EXPECT_TRUE(vegas_net_doubts(1.0, 0.0003, last, 0).empty());
  EXPECT_TRUE(vegas_net_doubts(1.039, 0.0003, last, 0).empty());  // 3.9 sigma
  // Nets and the iteration before them disagree.
  const auto off = vegas_net_doubts(1.041, 0.0003, last, 0);
  ASSERT_EQ(off.size(), 1u);
  EXPECT_NE(off[0].find("random iteration"), std::string::npos) << off[0];
  // With no iteration before them there is nothing to disagree with.
  EXPECT_TRUE(vegas_net_doubts(1.1, 0.0003, {0, NAN, 0, 0}, 0).empty());
  EXPECT_NE(vegas_net_doubts(1.0, 0.0003, last, 3)[0].find("NaN"), std::string::npos);
}

TEST(VegasConfig, PointsAreCheckedAndTheProbeComesOutOfTheAveragedSamples) {
  std::vector<ConfigIssue> issues;
  const std::string big =
      "[[job]]\nname = \"v\"\ndims = 2\nintegrand = \"x[0]\"\nsamples = "
      "1000000\nsampler = \"vegas\"\n";
  const auto jobs = parse_config(big + "points = \"auto\"\n", "v.toml", {}, issues);
  ASSERT_TRUE(issues.empty()) << issues[0].str();
  const Job& j = jobs.at(0);
  EXPECT_EQ(j.integral().vegas.points, VegasPoints::Auto);
  EXPECT_EQ(j.integral().vegas.warmup_samples, 20000u);
  // Two sets of kVegasProbeNets nets of 1024 (the largest power of two
  // that fits 16 times into a warm-up iteration).
  EXPECT_EQ(j.integral().vegas.probe_samples, 2 * kVegasProbeNets * 1024);
  EXPECT_EQ(5 * 20000 + j.integral().vegas.probe_samples + 2 * j.batch, j.samples);
  EXPECT_LE(j.samples, 1000000u);
  EXPECT_EQ(parse_config(big, "v.toml", {}, issues).at(0).integral().vegas.points,
            VegasPoints::Auto);  // the default
  // No probe for random points, nor for jobs too small for nets.
  const auto rnd = parse_config(big + "points = \"random\"\n", "v.toml", {}, issues);
  ASSERT_TRUE(issues.empty());
  EXPECT_EQ(rnd.at(0).integral().vegas.points, VegasPoints::Random);
  EXPECT_EQ(rnd.at(0).integral().vegas.probe_samples, 0u);
  EXPECT_EQ(rnd.at(0).batch, 450000u);
  const auto small = parse_config(std::string(kHead) + "sampler = \"vegas\"\npoints = \"auto\"\n",
                                  "v.toml", {}, issues);
  EXPECT_EQ(small.at(0).integral().vegas.probe_samples, 0u);
  // The value, and where nets cannot go.
  test::expect_config_issue(std::string(kHead) + "sampler = \"vegas\"\npoints = \"halton\"\n",
                            "points", "\"auto\", \"random\" or \"sobol\"");
  test::expect_config_issue(
      "[[job]]\nname = \"v\"\ndims = 3\ndomain = \"sphere\"\nintegrand = \"1\"\nsamples = "
      "100000\nsampler = \"vegas\"\npoints = \"sobol\"\n",
      "points", "domain = \"box\"");
  test::expect_config_issue(std::string(kHead) + "points = \"sobol\"\n", "points",
                            "sampler = \"vegas\"");
}

TEST(VegasConfig, KeysAreCheckedAndDefaulted) {
  std::vector<ConfigIssue> issues;
  const auto jobs =
      parse_config(std::string(kHead) + "sampler = \"vegas\"\n", "v.toml", {}, issues);
  ASSERT_TRUE(issues.empty());
  const Job& j = jobs.at(0);
  EXPECT_EQ(j.integral().vegas.iterations, 2);  // in 2 dimensions (default_vegas_iterations)
  EXPECT_EQ(j.integral().vegas.warmup, 5);
  EXPECT_EQ(j.integral().vegas.warmup_samples, 2000u);  // a tenth, over 5
  EXPECT_EQ(j.batch, 45000u);                           // the rest, over 2
  EXPECT_EQ(j.samples, 100000u);
  std::string five(kHead);
  five.replace(five.find("dims = 2"), 8, "dims = 5");
  const auto jobs5 = parse_config(five + "sampler = \"vegas\"\n", "v.toml", {}, issues);
  ASSERT_TRUE(issues.empty());
  EXPECT_EQ(jobs5.at(0).integral().vegas.iterations, 5);
  EXPECT_EQ(jobs5.at(0).batch, 18000u);
  test::expect_config_issue(std::string(kHead) + "iterations = 3\n", "iterations",
                            "sampler = \"vegas\"");
  test::expect_config_issue(std::string(kHead) + "sampler = \"vegas\"\nbatch = 1000\n", "batch",
                            "iterations");
  test::expect_config_issue(std::string(kHead) + "sampler = \"vegas\"\nbins = 1\n", "bins",
                            "from 2");
  // Warm-up iterations of 2000 samples cannot train 4096 intervals.
  test::expect_config_issue(std::string(kHead) + "sampler = \"vegas\"\nbins = 4096\n", "bins",
                            "at least 8192 samples");
  test::expect_config_issue(std::string(kHead) + "sampler = \"vegas\"\niterations = 0\n",
                            "iterations", "from 1");
  test::expect_config_issue(std::string(kHead) + "sampler = \"vegas\"\nbeta = 2.0\n", "beta",
                            "0 to 1");
  test::expect_config_issue(
      "[[job]]\nname = \"v\"\ndims = 2\nintegrand = \"x[0]\"\nsamples = 1e10\nsampler = "
      "\"vegas\"\nwarmup = 1\nwarmup_fraction = 0.5\n",
      "samples", "at most 2^31");
  test::expect_config_issue(std::string(kHead) + "sampler = \"vegas\"\ntarget_rel_error = 0.01\n",
                            "target", "not supported");
  test::expect_config_issue(
      "[[job]]\nname = \"v\"\ndims = 2\nintegrand = \"x[0]\"\nsamples = 1000\nsampler = "
      "\"vegas\"\n",
      "samples", "at least 64");
}

TEST(VegasWarmup, StillImprovingIsJudgedOnRelativeErrors) {
  // {estimate, standard_error}, equal samples.
  const auto its = [](std::vector<std::pair<double, double>> v) {
    std::vector<VegasIteration> r;
    for (auto [e, s] : v) {
      VegasIteration i;
      i.estimate = e;
      i.standard_error = s;
      i.samples = 1000;
      r.push_back(i);
    }
    return r;
  };
  EXPECT_FALSE(vegas_still_improving(its({{1, 0.1}})));
  EXPECT_TRUE(vegas_still_improving(its({{1, 0.1}, {1, 0.05}})));
  EXPECT_FALSE(vegas_still_improving(its({{1, 0.05}, {1, 0.1}})));
  // Relative: a far smaller error on a far smaller estimate is no gain.
  EXPECT_FALSE(vegas_still_improving(its({{1, 0.1}, {1e-6, 1e-6 * 0.2}})));
  // Below most of the three before: one noisy step up does not stop it...
  EXPECT_TRUE(vegas_still_improving(its({{1, 0.4}, {1, 0.2}, {1, 0.3}})));
  EXPECT_TRUE(vegas_still_improving(its({{1, 0.9}, {1, 0.4}, {1, 0.2}, {1, 0.3}})));
  // ...but one above two of them does.
  EXPECT_FALSE(vegas_still_improving(its({{1, 0.9}, {1, 0.25}, {1, 0.2}, {1, 0.3}})));
  // Lost (relative error above kVegasLostError): still looking for f.
  EXPECT_TRUE(vegas_still_improving(its({{1, 0.6}, {1, 0.7}})));
  // One before with nothing found counts as worse; the last with nothing
  // found is no gain.
  EXPECT_TRUE(vegas_still_improving(its({{0, 0}, {1, 0.1}})));
  EXPECT_FALSE(vegas_still_improving(its({{1, 0.1}, {0, 0}})));
  EXPECT_FALSE(vegas_still_improving(its({{1, 0.1}, {1, NAN}})));
}

TEST(VegasWarmup, GoesOnWithinItsLimits) {
  std::vector<ConfigIssue> issues;
  // 10 dimensions, 2^22 samples: 5 warm-up iterations of 83886, 5 averaged
  // ones of 3 hypercubes per axis.
  const std::string cfg =
      "[[job]]\nname = \"v\"\ndims = 10\nintegrand = \"x[0]\"\nsamples = 4194304\nsampler = "
      "\"vegas\"\npoints = \"random\"\n";
  const Job j = parse_config(cfg, "v.toml", {}, issues).at(0);
  ASSERT_TRUE(issues.empty()) << issues[0].str();
  const auto& v = j.integral().vegas;
  EXPECT_EQ(v.max_warmup_fraction, 0.5);
  EXPECT_EQ(vegas_averaged_samples(j, 5), j.batch);
  EXPECT_EQ(vegas_averaged_samples(j, 7), (5 * j.batch - 2 * v.warmup_samples) / 5);
  const int B = vegas_bins(j);
  EXPECT_TRUE(vegas_warmup_goes_on(0.2, true, j, 5, B));
  EXPECT_FALSE(vegas_warmup_goes_on(kVegasSettledMap, true, j, 5, B));  // settled
  EXPECT_FALSE(vegas_warmup_goes_on(0.2, false, j, 5, B));              // no longer improving
  // At most kVegasLongestWarmup times warmup iterations, and half the
  // samples (25 iterations of 83886 would be).
  EXPECT_TRUE(vegas_warmup_goes_on(0.2, true, j, 4 * 5 - 1, B));
  EXPECT_FALSE(vegas_warmup_goes_on(0.2, true, j, 4 * 5, B));
  Job held = j;
  held.integral().vegas.max_warmup_fraction = 0.2;  // 10 iterations
  EXPECT_TRUE(vegas_warmup_goes_on(0.2, true, held, 9, B));
  EXPECT_FALSE(vegas_warmup_goes_on(0.2, true, held, 10, B));
  held.integral().vegas.max_warmup_fraction = 0;  // never past warmup_fraction
  EXPECT_FALSE(vegas_warmup_goes_on(0.2, true, held, 5, B));
  // Fewer than kVegasSettleSamples samples to an interval: noise.
  EXPECT_FALSE(vegas_warmup_goes_on(
      0.2, true, j, 5, static_cast<int>(v.warmup_samples / kVegasSettleSamples) + 1));
  // Not where the averaged iterations would lose hypercubes: 3-d at 2^22
  // cuts 72 per axis, which 2 samples each just fit.
  const Job three =
      parse_config("[[job]]\nname = \"v\"\ndims = 3\nintegrand = \"x[0]\"\nsamples = "
                   "4194304\nsampler = \"vegas\"\npoints = \"random\"\n",
                   "v.toml", {}, issues)
          .at(0);
  ASSERT_EQ(plan_vegas_hypercubes(three.batch, 3, vegas_bins(three)).per_axis, 72);
  EXPECT_FALSE(vegas_warmup_goes_on(0.2, true, three, 5, vegas_bins(three)));
  // The key's range, and its sampler.
  test::expect_config_issue(std::string(kHead) + "sampler = \"vegas\"\nmax_warmup_fraction = 1\n",
                            "max_warmup_fraction", "0 to 0.9");
  test::expect_config_issue(std::string(kHead) + "max_warmup_fraction = 0.3\n",
                            "max_warmup_fraction", "sampler = \"vegas\"");
}

TEST(VegasConfig, OneIterationIsAllowed) {
  std::vector<ConfigIssue> issues;
  const auto jobs =
      parse_config(std::string(kHead) + "sampler = \"vegas\"\niterations = 1\nwarmup = 0\n",
                   "v.toml", {}, issues);
  ASSERT_TRUE(issues.empty()) << issues[0].str();
  EXPECT_EQ(jobs.at(0).batch, 100000u);
}

TEST(VegasConfig, SamplerOverrideSplitsSamplesToo) {
  std::vector<ConfigIssue> issues;
  Overrides ov;
  ov.sampler = Sampler::Vegas;
  const auto jobs = parse_config(std::string(kHead) + "batch = 1000\nsampler = \"plain\"\n",
                                 "v.toml", ov, issues);
  ASSERT_TRUE(issues.empty()) << issues[0].str();
  EXPECT_EQ(jobs.at(0).batch, 45000u);
}

}  // namespace
}  // namespace strata
