// Rejection importance sampling through `strata run` and `strata merge`: the
// acceptance reported, a warning when the pdf is not normalized, and shards
// that merge to the same bits, attempts and all.
#include <gtest/gtest.h>

#include <string>

#include "cli_support.hpp"

namespace strata {
namespace {

// int_0^1 x^2 dx with p = 2x: f / p = x / 2.
const char* kRamp =
    "dims = 1\nintegrand = \"x[0] * x[0]\"\n"
    "importance = { method = \"rejection\", pdf = \"2 * x[0]\", max = 2.0 }\n";

class RejectionCli : public test::Cli {};

TEST_F(RejectionCli, ReportsAcceptanceAndWarnsWhenThePdfIsWrong) {
  const auto good = write("good.toml", std::string("[[job]]\nname = \"ramp\"\nsamples = 100000\n") +
                                           kRamp + "exact = 0.3333333333333333\n");
  test::Proc r = test::run_strata("run " + good.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = test::read_json(out / "ramp.json");
  EXPECT_NEAR(j["acceptance"].get<double>(), 0.5, 0.01);
  EXPECT_GT(j["attempts"].get<std::uint64_t>(), 190000u);
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];

  // pdf = 1 over [0, 2] is not normalized (that would be 1/2).
  const auto bad = write("bad.toml", R"toml([[job]]
name = "flat"
samples = 100000
dims = 1
upper = 2.0
integrand = "x[0]"
importance = { method = "rejection", pdf = "1.0", max = 1.0 }
)toml");
  r = test::run_strata("run " + bad.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto w = test::read_json(out / "flat.json")["warnings"];
  ASSERT_EQ(w.size(), 1u) << w;
  EXPECT_NE(w[0].get<std::string>().find("not normalized"), std::string::npos) << w;
}

TEST_F(RejectionCli, ShardsMergeToTheSameBitsAndAttempts) {
  const auto cfg = write("r.toml", std::string("[[job]]\nname = \"ramp\"\nsamples = 400000\n"
                                               "batch = 25000\nsampler = \"plain\"\n") +
                                       kRamp);
  ASSERT_EQ(
      test::run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string()).status, 0);
  std::string parts;
  for (int i = 0; i < 3; ++i) {
    const auto d = dir / ("s" + std::to_string(i));
    ASSERT_EQ(test::run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) +
                               "/3 --out " + d.string())
                  .status,
              0);
    parts += (d / "ramp.json").string() + " ";
  }
  const test::Proc m = test::run_strata("merge " + parts + "--out " + (dir / "m").string());
  ASSERT_EQ(m.status, 0) << m.err;
  const auto whole = test::read_json(dir / "whole" / "ramp.json");
  const auto merged = test::read_json(dir / "m" / "ramp.json");
  EXPECT_EQ(test::numbers_of(whole), test::numbers_of(merged));
  EXPECT_EQ(whole["attempts"], merged["attempts"]);
  EXPECT_EQ(whole["acceptance"], merged["acceptance"]);
}

}  // namespace
}  // namespace strata
