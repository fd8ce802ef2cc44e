// VEGAS+ through `strata run` and `strata sweep`: the iterations in the
// result, shards refused, an interrupted run that leaves the previous result
// alone, and sweeps that run each point whole.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "cli_support.hpp"
#include "integrate/vegas.hpp"

namespace strata {
namespace {

const char* kHead = "[[job]]\nname = \"v\"\ndims = 2\nintegrand = \"x[0]\"\nsamples = 100000\n";

class VegasCli : public test::Cli {};

TEST_F(VegasCli, ResultCarriesTheIterationsAndRefusesShards) {
  // A map that pays (on x[0] alone vegas would fall back to the uniform map).
  const auto cfg = write("v.toml",
                         "[[job]]\nname = \"v\"\ndims = 2\nintegrand = \"exp(6 * x[0])\"\n"
                         "samples = 100000\nsampler = \"vegas\"\nexact = 67.07146558212251\n");
  test::Proc r = test::run_strata("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = test::read_json(out / "v.json");
  EXPECT_EQ(j["sampler"], "vegas");
  EXPECT_EQ(j["batches"], 7);  // 5 warm-up, 2 averaged (in 2 dimensions)
  EXPECT_EQ(j["iterations"].size(), 7u);
  EXPECT_EQ(j["iterations"][4]["averaged"], false);
  EXPECT_EQ(j["iterations"][5]["averaged"], true);
  EXPECT_TRUE(j["reliable"].get<bool>());
  EXPECT_TRUE(j.contains("chi2_dof"));
  EXPECT_TRUE(j.contains("chi2_p"));
  // The averaged iterations allow 150 hypercubes per axis, the warm-up's 31:
  // intervals the warm-up's hypercubes fit.
  EXPECT_EQ(j["sampler_params"]["map"], "adaptive");
  EXPECT_EQ(j["sampler_params"]["bins"], deep_vegas_bins(31, 150));
  EXPECT_LT(std::abs(j["estimate"].get<double>() - 67.07146558212251), 4 * j["stderr"].get<double>());
  // Same config and seed: the same bits.
  test::Proc again = test::run_strata("run " + cfg.string() + " --out " + (dir / "b").string());
  ASSERT_EQ(again.status, 0);
  EXPECT_EQ(test::numbers_of(j), test::numbers_of(test::read_json(dir / "b" / "v.json")));

  test::Proc s =
      test::run_strata("run " + cfg.string() + " --shard 0/2 --out " + (dir / "s").string());
  EXPECT_EQ(s.status, 2);
  EXPECT_NE(s.err.find("cannot be sharded"), std::string::npos) << s.err;
}

TEST_F(VegasCli, InterruptedRunLeavesThePreviousResultAlone) {
  const auto cfg = write("long.toml", R"toml([[job]]
name = "long"
dims = 3
integrand = "x[0] * x[1] + sin(x[2])"
samples = 1e10
sampler = "vegas"
)toml");
  // A short run first: its result must survive the interrupted one.
  test::Proc first =
      test::run_strata("run " + cfg.string() + " --samples 1e5 --out " + out.string());
  ASSERT_EQ(first.status, 0) << first.err;
  const std::string before = test::read_text(out / "long.json");
  auto c = test::start_strata("run " + cfg.string() + " --out " + out.string(), dir);
  // Late enough to land in the sampling on a loaded machine, long before
  // 1e10 samples are done.
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  ::kill(c.pid, SIGINT);
  const test::Proc p = test::wait_for(c);
  EXPECT_EQ(p.status, 130) << p.err;
  EXPECT_NE(p.err.find("nothing was saved"), std::string::npos) << p.err;
  EXPECT_EQ(test::read_text(out / "long.json"), before);
}

// Launches inside an iteration are sized in seconds and a stop is polled
// after each, so SIGINT stops a vegas job of long iterations promptly.
TEST_F(VegasCli, SigintStopsWithinALaunchInsideALongIteration) {
  const auto cfg = write("long.toml", R"toml([[job]]
name = "long"
dims = 3
integrand = "x[0] * x[1] + sin(x[2])"
samples = 1e10
sampler = "vegas"
)toml");
  auto c = test::start_strata("run " + cfg.string() + " --out " + out.string(), dir);
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(c.pid, SIGINT);
  const test::Proc p = test::wait_for(c);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(p.status, 130) << p.err;
  EXPECT_LT(took, 1.5) << "SIGINT took " << took << " s to stop a vegas run";
}

TEST_F(VegasCli, SweepsRunEachPointWhole) {
  const auto cfg = write("s.toml", std::string(kHead) + "exact = 0.5\n");
  test::Proc r = test::run_strata("sweep " + cfg.string() +
                                  " --samples 1e4:1e6:x10 --sampler vegas --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = test::read_json(out / "v.sweep.json");
  ASSERT_EQ(j["points"].size(), 3u);
  double last = INFINITY;
  for (const auto& p : j["points"]) {
    EXPECT_EQ(p["sampler"], "vegas");
    EXPECT_LT(p["stderr"].get<double>(), last);
    last = p["stderr"].get<double>();
  }
  test::Proc small = test::run_strata(
      "sweep " + cfg.string() + " --samples 1e3:1e4:x10 --sampler vegas --out " + out.string());
  EXPECT_EQ(small.status, 2);
  EXPECT_NE(small.err.find("fewer than 64"), std::string::npos) << small.err;
  test::Proc huge = test::run_strata("sweep " + cfg.string() +
                                     " --samples 1e4,1e11 --sampler vegas --out " + out.string());
  EXPECT_EQ(huge.status, 2);
  EXPECT_NE(huge.err.find("more than 2^31"), std::string::npos) << huge.err;
  const auto tab =
      write("t.toml", std::string(kHead) + "importance = { method = \"tabulated\" }\n");
  test::Proc mixed = test::run_strata("sweep " + tab.string() +
                                      " --samples 1e5,1e6 --sampler vegas --out " + out.string());
  EXPECT_EQ(mixed.status, 2);
  EXPECT_NE(mixed.err.find("do not compose"), std::string::npos) << mixed.err;
}

}  // namespace
}  // namespace strata
