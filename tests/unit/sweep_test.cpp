// Sweeps: the lists of sample counts users write, and the log-log fit of a
// sweep's slopes.
#include "core/fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/counts.hpp"

namespace {

TEST(Counts, ListsAndRanges) {
  std::string why;
  using V = std::vector<std::uint64_t>;
  EXPECT_EQ(*strata::parse_count_list("1e3:1e8:x10", &why),
            (V{1000, 10000, 100000, 1000000, 10000000, 100000000}));
  EXPECT_EQ(*strata::parse_count_list("100:1000:x2", &why), (V{100, 200, 400, 800}));
  EXPECT_EQ(*strata::parse_count_list("1e4,1_000,1e4,5", &why), (V{5, 1000, 10000}));
  EXPECT_EQ(*strata::parse_count_list("7", &why), (V{7}));
  for (const char* bad : {"", "1e3:1e2:x10", "1e3:1e4", "1e3:1e4:x1", "1e3:1e4:+10", "a,b",
                          "1e3,,1e4", "0,10", "1.5e0", "1e3:1e30:x10", "1:1e9:x1.01"})
    EXPECT_FALSE(strata::parse_count_list(bad, &why)) << bad;
  EXPECT_FALSE(strata::parse_count("0x10", &why));
  EXPECT_EQ(*strata::parse_count("2.5e3", &why), 2500u);
}

TEST(Fit, RecoversAPowerLaw) {
  std::vector<double> x, y, noisy;
  for (double n = 1e3; n <= 1e8; n *= 10) {
    x.push_back(n);
    y.push_back(3 / std::sqrt(n));
    noisy.push_back(3 / std::sqrt(n) * (x.size() % 2 ? 1.1 : 0.9));
  }
  const auto f = strata::fit_loglog(x, y);
  EXPECT_NEAR(f.slope, -0.5, 1e-12);
  EXPECT_NEAR(f.intercept, std::log10(3.0), 1e-12);
  EXPECT_LT(f.slope_stderr, 1e-12);
  EXPECT_EQ(f.points, 6u);
  const auto g = strata::fit_loglog(x, noisy);
  EXPECT_NEAR(g.slope, -0.5, 0.05);
  EXPECT_GT(g.slope_stderr, 0.001);
  EXPECT_TRUE(std::isnan(strata::fit_loglog({1, 2}, {1, 0.5}).slope_stderr));
  EXPECT_EQ(strata::fit_loglog({1, 10, 100}, {1, 0, NAN}).points, 1u);
}

}  // namespace
