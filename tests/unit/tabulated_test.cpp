// Tabulated importance sampling on the host: the density cut from a pilot
// run's histogram, and settings that make no sense refused with their key.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "config_support.hpp"
#include "integrate/vegas.hpp"
#include "strata/config.hpp"

namespace strata {
namespace {

TEST(TabulatedMap, CutsTheHistogramAtItsQuantiles) {
  // Weight 3 on [0, 1/4), 1 on the rest: half the mass each side of 1/4.
  const VegasMap m = tabulated_map(1, 4, {3, 1, 1, 1}, 0.0);
  EXPECT_NEAR(m.edge(0, 1), 0.125, 1e-15);
  EXPECT_NEAR(m.edge(0, 2), 0.25, 1e-15);
  EXPECT_NEAR(m.edge(0, 3), 0.625, 1e-15);
  // The floor mixes in the uniform density; an empty axis stays uniform.
  const VegasMap f = tabulated_map(2, 4, {1, 0, 0, 0, 0, 0, 0, 0}, 0.2);
  // Mass (0.8 + 0.05, 0.05, 0.05, 0.05): the first quarter holds 0.85.
  EXPECT_NEAR(f.edge(0, 1), 0.25 * 0.25 / 0.85, 1e-15);
  EXPECT_GT(f.edge(0, 3) - f.edge(0, 2), 0);  // nothing collapses
  for (int i = 0; i <= 4; ++i) EXPECT_DOUBLE_EQ(f.edge(1, i), i / 4.0);
}

TEST(Tabulated, ConfigErrorsNameTheKey) {
  const std::string head = "[[job]]\nname = \"t\"\ndims = 1\nintegrand = \"x[0]\"\nsamples = 1e5\n";
  auto expect = [&](const std::string& extra, const std::string& key, const std::string& words) {
    test::expect_config_issue(head + extra, key, words);
  };

  expect("importance = { method = \"tabulated\", bins = 1 }\n", "importance.bins", "from 2");
  expect("importance = { method = \"tabulated\", floor = 1.5 }\n", "importance.floor", "0 to 1");
  expect("importance = { method = \"tabulated\", pilot = 10 }\n", "importance.pilot", "from 64");
  expect("importance = { method = \"tabulated\", pdf = \"1\" }\n", "importance.pdf", "tabulated");
  expect("domain = \"sphere\"\nimportance = { method = \"tabulated\" }\n", "importance.method",
         "box");
  expect("sampler = \"vegas\"\nimportance = { method = \"tabulated\" }\n", "importance", "vegas");
  // The default pilot: a tenth of the samples, at least 2^14.
  std::vector<ConfigIssue> issues;
  auto jobs =
      parse_config(head + "importance = { method = \"tabulated\" }\n", "t.toml", {}, issues);
  ASSERT_TRUE(issues.empty());
  EXPECT_EQ(jobs[0].integral().importance.pilot, 16384u);
  EXPECT_EQ(jobs[0].integral().importance.bins, 64);
}

}  // namespace
}  // namespace strata
