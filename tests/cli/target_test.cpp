// Stopping at a target error through `strata run`: the result says whether
// it converged, and sharding or sweeping a target run is refused.
#include <gtest/gtest.h>

#include "cli_support.hpp"

namespace strata {
namespace {

using strata::test::Cli;
using strata::test::read_json;
using strata::test::run_strata;

TEST_F(Cli, ATargetRunReportsWhetherItConverged) {
  auto cfg = write("t.toml", R"toml([[job]]
name = "met"
dims = 3
integrand = "exp(-x[0] * x[1] * x[2])"
samples = 1e8
target_rel_error = 1e-5

[[job]]
name = "missed"
dims = 3
integrand = "exp(-x[0] * x[1] * x[2])"
samples = 1e5
sampler = "plain"
target_abs_error = 1e-9
)toml");
  auto r = run_strata("run " + cfg.string() + " -q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto met = read_json(out / "met.json");
  EXPECT_EQ(met["converged"], true);
  EXPECT_LT(met["samples"].get<double>(), met["max_samples"].get<double>());
  EXPECT_LE(met["stderr"].get<double>(), 1e-5 * met["estimate"].get<double>());
  const auto missed = read_json(out / "missed.json");
  EXPECT_EQ(missed["converged"], false);
  EXPECT_EQ(missed["samples"], 100000);
  ASSERT_FALSE(missed["warnings"].empty());
  EXPECT_NE(missed["warnings"].back().get<std::string>().find("not reached"), std::string::npos);

  auto sharded = run_strata("run " + cfg.string() + " --shard 0/2 --out " + out.string());
  EXPECT_EQ(sharded.status, 2);
  EXPECT_NE(sharded.err.find("cannot be sharded"), std::string::npos) << sharded.err;
  auto swept = run_strata("sweep " + cfg.string() + " --samples 1e3,1e4 --out " + out.string());
  EXPECT_EQ(swept.status, 2);
  EXPECT_NE(swept.err.find("sets its own sample counts"), std::string::npos) << swept.err;
  auto bad = write("b.toml",
                   "[[job]]\nname = \"b\"\ndims = 1\nintegrand = \"x[0]\"\n"
                   "samples = 100\ntarget_rel_error = 0\n");
  auto b = run_strata("run " + bad.string() + " --out " + out.string());
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.err.find("job[0].target_rel_error"), std::string::npos) << b.err;
}

}  // namespace
}  // namespace strata
