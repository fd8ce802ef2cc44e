// Chan's merge against a two-pass computation done in long double.
#include "core/moments.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace strata {
namespace {

struct TwoPass {
  long double mean = 0, m2 = 0;
};
TwoPass two_pass(const std::vector<double>& x) {
  TwoPass t;
  for (double v : x) t.mean += v;
  t.mean /= static_cast<long double>(x.size());
  for (double v : x) t.m2 += (v - t.mean) * (v - t.mean);
  return t;
}

Moments of(const std::vector<double>& x, std::size_t from, std::size_t to) {
  Moments m;
  for (std::size_t i = from; i < to; ++i) m.add(x[i]);
  return m;
}

TEST(Moments, WelfordMatchesTwoPass) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> d(3.0, 2.0);
  std::vector<double> x(10000);
  for (auto& v : x) v = d(rng);
  Moments m = of(x, 0, x.size());
  TwoPass t = two_pass(x);
  EXPECT_EQ(m.n, 10000);
  EXPECT_NEAR(m.mean, static_cast<double>(t.mean), 1e-13);
  EXPECT_NEAR(m.m2 / static_cast<double>(t.m2), 1.0, 1e-12);
}

TEST(Moments, MergeOfVeryUnequalParts) {
  // A large mean with a small spread is where naive sum-of-squares fails.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> d(1.0e6, 1.0e-2);
  std::vector<double> x(200001);
  for (auto& v : x) v = d(rng);
  for (std::size_t cut : {std::size_t{1}, std::size_t{3}, std::size_t{1000}, x.size() - 1}) {
    Moments a = of(x, 0, cut), b = of(x, cut, x.size());
    Moments ab = a, ba = b;
    ab.merge(b);
    ba.merge(a);
    TwoPass t = two_pass(x);
    for (const Moments& m : {ab, ba}) {
      EXPECT_EQ(m.n, static_cast<double>(x.size()));
      // Rounding at 1e6 is 1e-10 a step; the mean is good to 1e-13 relative.
      EXPECT_NEAR(m.mean, static_cast<double>(t.mean), 1e-13 * 1e6) << "cut " << cut;
      EXPECT_NEAR(m.m2 / static_cast<double>(t.m2), 1.0, 1e-8) << "cut " << cut;
    }
  }
}

TEST(Moments, MergeWithEmptyIsIdentity) {
  Moments a{5, 2.0, 3.0}, e;
  Moments x = a;
  x.merge(e);
  EXPECT_EQ(x.n, a.n);
  EXPECT_EQ(x.mean, a.mean);
  EXPECT_EQ(x.m2, a.m2);
  e.merge(a);
  EXPECT_EQ(e.mean, a.mean);
}

TEST(Moments, ManyPiecesMatchTwoPass) {
  std::mt19937_64 rng(3);
  std::exponential_distribution<double> d(0.5);
  std::vector<double> x(65536);
  for (auto& v : x) v = d(rng);
  Moments total;
  for (std::size_t i = 0; i < x.size(); i += 1000)
    total.merge(of(x, i, std::min(x.size(), i + 1000)));
  TwoPass t = two_pass(x);
  EXPECT_NEAR(total.mean, static_cast<double>(t.mean), 1e-12);
  EXPECT_NEAR(total.m2 / static_cast<double>(t.m2), 1.0, 1e-12);
}

}  // namespace
}  // namespace strata
