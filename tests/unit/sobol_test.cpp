// Sobol' points on the host: the direction numbers against published
// points, the net property of every dimension, and the scramble.
#include "rng/sobol.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sobol_points.hpp"

namespace strata {
namespace {

using test::sobol_point;
using test::sobol_scrambled_point;

// The first 16 points of dimensions 1, 2, 3, 100, 512 and 1024 of the
// unscrambled sequence with the new-joe-kuo-6.21201 numbers, as SciPy 1.x
// (scipy.stats.qmc.Sobol(d=1024, scramble=False).random(16)) gives them. SciPy
// returns them in Gray-code order: its point i is point i ^ (i >> 1) in the
// natural order strata uses.
const double kScipy[16][6] = {{0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
                              {0.5, 0.5, 0.5, 0.5, 0.5, 0.5},
                              {0.75, 0.25, 0.25, 0.75, 0.75, 0.75},
                              {0.25, 0.75, 0.75, 0.25, 0.25, 0.25},
                              {0.375, 0.375, 0.625, 0.875, 0.375, 0.875},
                              {0.875, 0.875, 0.125, 0.375, 0.875, 0.375},
                              {0.625, 0.125, 0.875, 0.125, 0.625, 0.125},
                              {0.125, 0.625, 0.375, 0.625, 0.125, 0.625},
                              {0.1875, 0.3125, 0.9375, 0.9375, 0.1875, 0.0625},
                              {0.6875, 0.8125, 0.4375, 0.4375, 0.6875, 0.5625},
                              {0.9375, 0.0625, 0.6875, 0.1875, 0.9375, 0.8125},
                              {0.4375, 0.5625, 0.1875, 0.6875, 0.4375, 0.3125},
                              {0.3125, 0.1875, 0.3125, 0.0625, 0.3125, 0.9375},
                              {0.8125, 0.6875, 0.8125, 0.5625, 0.8125, 0.4375},
                              {0.5625, 0.4375, 0.0625, 0.8125, 0.5625, 0.1875},
                              {0.0625, 0.9375, 0.5625, 0.3125, 0.0625, 0.6875}};

TEST(Sobol, MatchesPublishedPoints) {
  const int dims[6] = {0, 1, 2, 99, 511, 1023};
  for (std::uint32_t i = 0; i < 16; ++i)
    for (int c = 0; c < 6; ++c)
      EXPECT_EQ(sobol_point(dims[c], i ^ (i >> 1)) * 0x1p-32, kScipy[i][c])
          << "point " << i << " dimension " << dims[c] + 1;
}

// Every one-dimensional projection of the first 2^m points is a (0, m, 1)-net:
// one point in each interval [k/2^m, (k+1)/2^m). A wrong direction number
// breaks it somewhere.
bool is_net(const std::vector<std::uint32_t>& points, int m) {
  std::vector<bool> seen(std::size_t{1} << m, false);
  for (auto p : points) {
    const std::uint32_t cell = p >> (32 - m);
    if (seen[cell]) return false;
    seen[cell] = true;
  }
  return true;
}

TEST(Sobol, EveryDimensionIsANet) {
  constexpr int m = 12;
  for (int d = 0; d < kSobolMaxDims; ++d) {
    std::vector<std::uint32_t> pts;
    for (std::uint32_t j = 0; j < (1u << m); ++j) pts.push_back(sobol_point(d, j));
    ASSERT_TRUE(is_net(pts, m)) << "dimension " << d + 1;
  }
}

TEST(Sobol, ScrambledBatchesAreNetsAndDifferFromEachOther) {
  constexpr int m = 10, dims = 64;
  std::vector<std::uint32_t> a, b;
  sobol_scramble(7, 123, 0, dims, m, &a);
  sobol_scramble(7, 123, 1, dims, m, &b);
  ASSERT_EQ(a.size(), static_cast<std::size_t>(dims * (m + 1)));
  EXPECT_NE(a, b);
  std::vector<std::uint32_t> again;
  sobol_scramble(7, 123, 0, dims, m, &again);
  EXPECT_EQ(a, again) << "the scramble is a function of seed, stream and batch";
  for (int d = 0; d < dims; ++d) {
    std::vector<std::uint32_t> pts;
    for (std::uint32_t j = 0; j < (1u << m); ++j)
      pts.push_back(sobol_scrambled_point(&a[static_cast<std::size_t>(d * (m + 1))], m, j));
    EXPECT_TRUE(is_net(pts, m)) << "dimension " << d + 1;
    EXPECT_NE(pts[0], 0u) << "the shift moves the first point off the origin";
  }
}

// The mean of each coordinate over many scrambles is 1/2: each scrambled
// point is uniform, which is what makes the estimator unbiased.
TEST(Sobol, ScrambledPointsAreUniform) {
  constexpr int m = 4, reps = 4000;
  double sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0};
  for (int r = 0; r < reps; ++r) {
    std::vector<std::uint32_t> w;
    sobol_scramble(1, 9, static_cast<std::uint64_t>(r), 3, m, &w);
    for (int d = 0; d < 3; ++d) {
      const double u =
          (sobol_scrambled_point(&w[static_cast<std::size_t>(d * (m + 1))], m, 5) + 0.5) * 0x1p-32;
      sum[d] += u;
      sum2[d] += u * u;
    }
  }
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(sum[d] / reps, 0.5, 4 * std::sqrt(1.0 / 12 / reps)) << d;
    EXPECT_NEAR(sum2[d] / reps, 1.0 / 3, 4 * std::sqrt(4.0 / 45 / reps)) << d;
  }
}

}  // namespace
}  // namespace strata
