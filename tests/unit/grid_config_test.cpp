// [job.grid]: lists and ranges make the product of their values, the grid's
// parameters join params, the description round-trips, and each bad grid
// names its key.
#include <gtest/gtest.h>

#include <string>

#include "config_support.hpp"
#include "integrate/integrate_source.hpp"
#include "strata/config.hpp"

namespace strata {
namespace {

const std::string kHead =
    "[[job]]\nname = \"g\"\ndims = 1\nintegrand = \"exp(-a * x[0]) + b + k\"\nsamples = "
    "100000\nparams = { k = 3 }\n";

Job grid(const std::string& body) { return test::job_from_toml(kHead + body); }

TEST(GridConfig, ListsAndRangesMakeTheirProduct) {
  const Job j = grid("[job.grid]\nb = \"1:8:x2\"\na = [0.5, 1.5]\n");
  const Grid& g = j.integral().grid;
  EXPECT_EQ(g.names, (std::vector<std::string>{"a", "b"}));  // sorted
  ASSERT_EQ(g.size(), 8u);
  EXPECT_EQ(g.points[0], (std::vector<double>{0.5, 1}));
  EXPECT_EQ(g.points[3], (std::vector<double>{0.5, 8}));
  EXPECT_EQ(g.points[4], (std::vector<double>{1.5, 1}));
  EXPECT_FALSE(g.common_random_numbers);
  // The grid's parameters are real constants beside params', at the first
  // point's values.
  ASSERT_EQ(j.integral().params.size(), 3u);
  EXPECT_EQ(j.integral().params[0].name, "a");
  EXPECT_FALSE(j.integral().params[0].is_integer);
  EXPECT_EQ(j.integral().params[0].real, 0.5);
  EXPECT_EQ(j.integral().params[2].name, "k");
  // A step range keeps its last value where a step lands on it.
  const Job s = grid("[job.grid]\na = \"0:1:+0.1\"\nb = [2]\n");
  ASSERT_EQ(s.integral().grid.size(), 11u);
  EXPECT_EQ(s.integral().grid.points[10][0], 1.0);
  EXPECT_NEAR(s.integral().grid.points[3][0], 0.3, 1e-15);
  EXPECT_EQ(grid("[job.grid]\na = \"1:10:x3\"\nb = [0]\n").integral().grid.size(), 3u);  // 1 3 9
}

TEST(GridConfig, EachPointHasItsRowOfReals) {
  const Job j = grid("[job.grid]\na = [0.5, 1.5]\nb = [7]\n");
  const JobData d = job_data(j);
  // Per row: lower, width, then a and b (k is an integer).
  ASSERT_EQ(reals_per_point(j), 4u);
  ASSERT_EQ(d.reals.size(), 8u);
  EXPECT_EQ(d.reals[2], 0.5);
  EXPECT_EQ(d.reals[3], 7);
  EXPECT_EQ(d.reals[6], 1.5);
  EXPECT_EQ(d.reals[7], 7);
  EXPECT_EQ(d.ints[0], 3);
}

TEST(GridConfig, TheDescriptionRoundTrips) {
  const Job j = grid("common_random_numbers = true\n[job.grid]\na = [0.5, 1.5]\nb = [7, 8]\n");
  const Job back = job_from_resolved(j.resolved());
  EXPECT_EQ(back.integral().grid.names, j.integral().grid.names);
  EXPECT_EQ(back.integral().grid.points, j.integral().grid.points);
  EXPECT_TRUE(back.integral().grid.common_random_numbers);
  EXPECT_EQ(back.hash(), j.hash());
  // Another grid is another job; a job without one keeps its hash.
  EXPECT_NE(grid("[job.grid]\na = [0.5]\nb = [7, 8]\n").hash(), j.hash());
  EXPECT_FALSE(test::job_from_toml(kHead).resolved().contains("grid"));
}

TEST(GridConfig, EveryPointRunsWholeBatches) {
  // A plain grid too: its points follow one another in whole batches.
  const Job j = grid("sampler = \"plain\"\nbatch = 30000\n[job.grid]\na = [1, 2]\nb = [0]\n");
  EXPECT_EQ(j.integral().grid.point_samples, 90000u);
  // The job's samples are every point's.
  EXPECT_EQ(j.samples, 2 * 90000u);
  EXPECT_EQ(j.batches(), 2 * 3u);
  EXPECT_EQ(j.requested_samples, 2 * 100000u);
}

TEST(GridConfig, BadGridsNameTheirKey) {
  const std::string h = kHead;
  test::expect_config_issue(h + "[job.grid]\na = [1]\nz = [1]\n", "grid.z", "does not use 'z'");
  test::expect_config_issue(h + "[job.grid]\na = [1]\nb = [1]\nk = [1]\n", "grid.k",
                            "also in params");
  test::expect_config_issue(h + "[job.grid]\na = []\n", "grid.a", "is empty");
  test::expect_config_issue(h + "[job.grid]\na = \"0:1:x2\"\n", "grid.a", "lo > 0");
  test::expect_config_issue(h + "[job.grid]\na = \"1:2:*2\"\n", "grid.a", "is not a range");
  test::expect_config_issue(h + "[job.grid]\na = \"1:2:+nan\"\n", "grid.a", "is not a range");
  test::expect_config_issue(h + "[job.grid]\na = [inf]\n", "grid.a[0]", "finite number");
  test::expect_config_issue(h + "[job.grid]\n1a = [1]\n", "grid.1a", "C identifier");
  test::expect_config_issue(h + "grid = 3\n", "grid", "must be a table");
  test::expect_config_issue(h + "[job.grid]\na = \"1:1000000:+1\"\n", "grid", "the limit");
  test::expect_config_issue(h + "[job.grid]\nfile = \"p.csv\"\na = [1]\n", "grid.file",
                            "put every parameter in the file");
  test::expect_config_issue(h + "common_random_numbers = 1\n", "common_random_numbers",
                            "true or false");
  test::expect_config_issue(h + "exact = 1.0\n[job.grid]\na = [1]\n", "grid", "drop exact");
  test::expect_config_issue(
      h + "importance = { method = \"tabulated\" }\n[job.grid]\na = [1]\n", "grid",
      "tabulated importance");
  test::expect_config_issue(
      h + "[job.sweep]\nsamples = [1000, 10000]\nsamplers = [\"plain\", \"vegas\"]\n"
          "[job.grid]\na = [1]\n",
      "sweep.samplers", "vegas does not run a grid yet");
}

}  // namespace
}  // namespace strata
