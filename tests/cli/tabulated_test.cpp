// Tabulated importance sampling through `strata run` and `strata merge`:
// shards that merge to the same bits (each shard runs the same pilot).
#include <gtest/gtest.h>

#include <string>

#include "cli_support.hpp"

namespace strata {
namespace {

// A separable product peak in 4-d, exact prod c (atan(c (1 - w)) + atan(c w)).
const char* kPeak =
    "dims = 4\nintegrand = \"real p = 1; for (int i = 0; i < DIMS; ++i) { real t = x[i] - 0.3; "
    "p *= 1 / (0.01 + t * t); } return p;\"\n";

class TabulatedCli : public test::Cli {};

// (On a box that is not the unit cube, so that a merge which lost the
// importance method would scale the estimate by the box's volume.)
TEST_F(TabulatedCli, ShardsMergeToTheSameBits) {
  const auto cfg = write("t.toml", std::string("[[job]]\nname = \"t\"\nsamples = 400000\n"
                                               "batch = 25000\nsampler = \"stratified\"\n"
                                               "upper = [1.0, 1.0, 1.0, 2.0]\n"
                                               "importance = { method = \"tabulated\" }\n") +
                                       kPeak);
  ASSERT_EQ(
      test::run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string()).status, 0);
  std::string parts;
  for (int i = 0; i < 2; ++i) {
    const auto d = dir / ("s" + std::to_string(i));
    ASSERT_EQ(test::run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) +
                               "/2 --out " + d.string())
                  .status,
              0);
    parts += (d / "t.json").string() + " ";
  }
  const test::Proc m = test::run_strata("merge " + parts + "--out " + (dir / "m").string());
  ASSERT_EQ(m.status, 0) << m.err;
  const auto whole = test::read_json(dir / "whole" / "t.json");
  EXPECT_EQ(test::numbers_of(whole), test::numbers_of(test::read_json(dir / "m" / "t.json")));
  EXPECT_EQ(whole["pilot_samples"], 40000);  // a tenth of the samples
}

}  // namespace
}  // namespace strata
