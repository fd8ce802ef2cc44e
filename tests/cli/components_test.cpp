// Vector-valued jobs through `strata run`: the result's arrays per
// component and its covariance, shards that merge to a whole run's bits,
// and an integrand that disagrees with its components refused with exit
// status 2 at its line, nothing written.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/checkpoint.hpp"

#include "cli_support.hpp"

namespace {

using namespace strata::test;

const char* kMoments = R"toml([[job]]
name = "moments"
dims = 1
integrand = ["1", "x[0]", "x[0] * x[0]"]
samples = 300000
batch = 30000
sampler = "plain"
covariance = true
exact = [1, 0.5, 0.3333333333333333]
)toml";

TEST_F(Cli, AVectorJobWritesItsComponentsAndTheirCovariance) {
  const auto cfg = write("m.toml", kMoments);
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("moments: 3 components, 300000 samples"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  [2] 0.333"), std::string::npos) << r.out;
  const auto res = read_json(out / "moments.json");
  EXPECT_EQ(res["components"], 3);
  ASSERT_EQ(res["estimate"].size(), 3u);
  ASSERT_EQ(res["stderr"].size(), 3u);
  ASSERT_EQ(res["ci95"].size(), 3u);
  const double exact[] = {1, 0.5, 1.0 / 3};
  for (int k = 0; k < 3; ++k) {
    const double est = res["estimate"][k].get<double>();
    const double se = res["stderr"][k].get<double>();
    EXPECT_LE(std::abs(est - exact[k]), 4 * se + 1e-12) << "component " << k;
    EXPECT_LE(res["ci95"][k][0].get<double>(), est);
  }
  // Plain samples of x and x^2: their covariance is (E x^3 - E x E x^2) / N
  // = (1/4 - 1/6) / N, to the spread of its estimate (a few percent here).
  ASSERT_EQ(res["covariance"].size(), 3u);
  const double c12 = res["covariance"][1][2].get<double>();
  EXPECT_EQ(c12, res["covariance"][2][1].get<double>());
  EXPECT_NEAR(c12 * 300000, 1.0 / 12, 0.01);
  EXPECT_EQ(res["covariance"][0][1].get<double>(), 0);  // the constant has no spread
  EXPECT_EQ(res["used"], 300000);
  ASSERT_EQ(res["error"].size(), 3u);
  EXPECT_EQ(res["error"][1].get<double>(), res["estimate"][1].get<double>() - 0.5);
  EXPECT_NE(r.out.find(" σ)"), std::string::npos) << r.out;
}

TEST_F(Cli, VectorShardsMergeToTheWholeRunsBits) {
  for (const char* sampler : {"plain", "stratified"}) {
    std::string toml = kMoments;
    toml.replace(toml.find("\"plain\""), 7, std::string("\"") + sampler + "\"");
    const auto cfg = write("m.toml", toml);
    const auto whole = dir / (std::string("whole-") + sampler);
    ASSERT_EQ(run_strata("run " + cfg.string() + " -q --out " + whole.string()).status, 0);
    std::string parts;
    for (int i = 0; i < 3; ++i) {
      const auto d = dir / (std::string(sampler) + std::to_string(i));
      Proc r = run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) + "/3 --out " +
                          d.string());
      ASSERT_EQ(r.status, 0) << r.err;
      parts += d.string() + " ";
    }
    const auto merged = dir / (std::string("merged-") + sampler);
    Proc m = run_strata("merge " + parts + "--out " + merged.string());
    ASSERT_EQ(m.status, 0) << m.err;
    EXPECT_NE(m.out.find("moments: 3 components from 3 shards"), std::string::npos) << m.out;
    auto a = read_json(merged / "moments.json"), b = read_json(whole / "moments.json");
    for (const char* k : {"estimate", "stderr", "variance", "ci95", "covariance", "used"})
      EXPECT_EQ(a[k], b[k]) << sampler << " " << k;
  }
}

TEST_F(Cli, AVectorJobStoppedAtItsTimeLimitResumesToTheWholeRunsBits) {
  // A few seconds of sampling, stopped after a fraction of one with its
  // checkpoint kept, then resumed: the checkpoint's K tallies and
  // co-moments pass the integrity checks and go on to the same bits.
  const auto cfg = write("long.toml", R"toml([[job]]
name = "long"
dims = 3
integrand = ["x[0] * x[1]", "sin(x[2])", "x[0] * x[1] * sin(x[2])"]
samples = 1.5e8
batch = 1000000
sampler = "plain"
covariance = true
)toml");
  // Built (and cached) first: the time limit bounds a build too, and a cold
  // compile on a busy machine takes longer than it.
  ASSERT_EQ(run_strata("check " + cfg.string()).status, 0);
  Proc t = run_strata("run " + cfg.string() + " --checkpoint-every 0.01 --time-limit 0.3 --out " +
                      out.string());
  ASSERT_EQ(t.status, 1) << t.err;
  ASSERT_TRUE(std::filesystem::exists(strata::checkpoint_path(out, "long"))) << t.err;
  EXPECT_FALSE(std::filesystem::exists(out / "long.json"));
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("resuming from its checkpoint"), std::string::npos) << r.out;
  Proc w = run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string());
  ASSERT_EQ(w.status, 0) << w.err;
  auto a = read_json(out / "long.json"), b = read_json(dir / "whole" / "long.json");
  for (const char* k : {"estimate", "stderr", "covariance", "used"}) EXPECT_EQ(a[k], b[k]) << k;
  EXPECT_EQ(a["resumes"], 1);
}

TEST_F(Cli, AGridOfVectorIntegralsWritesEachComponentsColumnsAndMergesToItsBits) {
  const auto cfg = write("g.toml", R"toml([[job]]
name = "gc"
dims = 1
integrand = ["exp(-a * x[0])", "x[0] * exp(-a * x[0])"]
samples = 65536
batch = 8192
covariance = true
[job.grid]
a = [0.5, 1, 4]
)toml");
  const auto whole = dir / "whole";
  Proc r = run_strata("run " + cfg.string() + " -q --out " + whole.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = csv_rows(whole / "gc.grid.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"a", "estimate[0]", "stderr[0]", "estimate[1]",
                                               "stderr[1]", "samples", "converged"}));
  const auto g = read_json(whole / "gc.grid.json");
  EXPECT_EQ(g["components"], 2);
  ASSERT_EQ(g["points"][2]["estimate"].size(), 2u);
  EXPECT_EQ(g["points"][2]["estimate"][1].get<double>(), std::stod(rows[3][3]));
  EXPECT_EQ(g["points"][0]["covariance"].size(), 2u);
  std::string parts;
  for (int i = 0; i < 2; ++i) {
    const auto d = dir / ("part" + std::to_string(i));
    ASSERT_EQ(run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) + "/2 --out " +
                         d.string())
                  .status,
              0);
    parts += d.string() + " ";
  }
  Proc m = run_strata("merge " + parts + "--out " + (dir / "merged").string());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_EQ(read_text(dir / "merged" / "gc.grid.csv"), read_text(whole / "gc.grid.csv"));
  EXPECT_EQ(read_json(dir / "merged" / "gc.grid.json"), g);
}

TEST_F(Cli, AnIntegrandThatDisagreesWithItsComponentsIsRefusedAtItsLine) {
  const auto cfg = write("bad.toml", "[[job]]\nname = \"bad\"\ndims = 1\nsamples = 1000\n"
                                     "components = 2\nintegrand = \"\"\"\nout[0] = x[0];\n"
                                     "out[3] = 1;\n\"\"\"\n");
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("bad.toml:8: job[0].integrand: writes out[3]"), std::string::npos) << r.err;
  EXPECT_EQ(files_in_out(), 0u);
}

TEST_F(Cli, CompareRanksTheSamplersOfAVectorJobByTheirComponents) {
  const auto cfg = write("m.toml", R"toml([[job]]
name = "moments"
dims = 2
integrand = ["1", "exp(x[0] + x[1])", "x[0] * x[1] * x[1]"]
samples = 100000
exact = [1, 2.9524924420125593, 0.16666666666666666]
)toml");
  Proc t = run_strata("compare " + cfg.string() + " --samples 1e5");
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("3 components (efficiency: the median over them"), std::string::npos)
      << t.out;
  EXPECT_NE(t.out.find("max |error|/σ"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("* most efficient: the largest median"), std::string::npos) << t.out;
  // vegas's row says why it cannot run the job.
  EXPECT_NE(t.out.find("vegas (one map for every component) is not supported"),
            std::string::npos)
      << t.out;

  Proc j = run_strata("compare " + cfg.string() + " --samples 1e5 --json");
  ASSERT_EQ(j.status, 0) << j.err;
  const auto rows = nlohmann::json::parse(j.out);
  std::size_t ran = 0, best = 0;
  for (const auto& r : rows) {
    if (r["status"] != "ok") {
      EXPECT_EQ(r["sampler"], "vegas") << r.dump();
      continue;
    }
    ++ran;
    best += r["best"].get<bool>();
    ASSERT_EQ(r["estimate"].size(), 3u) << r.dump();
    ASSERT_EQ(r["stderr"].size(), 3u);
    ASSERT_EQ(r["efficiencies"].size(), 3u);
    EXPECT_TRUE(r["efficiencies"][0].is_null());  // the constant has no error
    ASSERT_EQ(r["error_sigmas"].size(), 3u);
    for (int k = 1; k < 3; ++k) {
      EXPECT_LT(std::abs(r["error_sigmas"][k].get<double>()), 5) << r.dump();
      EXPECT_GT(r["efficiencies"][k].get<double>(), 0);
    }
    // The row's efficiency is the median of its components'.
    const double e1 = r["efficiencies"][1].get<double>(), e2 = r["efficiencies"][2].get<double>();
    EXPECT_NEAR(r["efficiency"].get<double>(), (e1 + e2) / 2, 1e-9 * (e1 + e2));
    if (r["sampler"] == "plain") EXPECT_NEAR(r["efficiency"].get<double>(), 1, 1e-12);
  }
  EXPECT_EQ(ran, 4u);  // plain, stratified, latin, sobol
  EXPECT_EQ(best, 1u);
}

TEST_F(Cli, AVectorSweepHasEachComponentAtEachCountWithARunsBits) {
  const auto cfg = write("m.toml", kMoments);
  const std::string args =
      "sweep " + cfg.string() + " --samples 3e5,3e6,3e7 --sampler plain,stratified -q";
  Proc s = run_strata(args + " --out " + out.string());
  ASSERT_EQ(s.status, 0) << s.err;
  const auto rows = csv_rows(out / "moments.sweep.csv");
  ASSERT_EQ(rows.size(), 7u);  // a header, two samplers at three counts
  const std::vector<std::string> head = {"sampler",  "samples",     "batch",     "batches",
                                         "estimate[0]", "stderr[0]", "error[0]", "estimate[1]"};
  for (std::size_t i = 0; i < head.size(); ++i) EXPECT_EQ(rows[0][i], head[i]);
  EXPECT_EQ(rows[0].back(), "seconds");
  const auto j = read_json(out / "moments.sweep.json");
  EXPECT_EQ(j["components"], 3);
  ASSERT_EQ(j["points"].size(), 6u);
  for (const auto& p : j["points"]) {
    ASSERT_EQ(p["estimate"].size(), 3u);
    ASSERT_EQ(p["error"].size(), 3u);
    ASSERT_EQ(p["covariance"].size(), 3u);
  }
  // The median error over the components falls as N^-1/2; each
  // component's own slope is given (the constant's error is 0: no slope).
  for (const char* sm : {"plain", "stratified"}) {
    const auto& f = j["fits"][sm];
    EXPECT_NEAR(f["slope"].get<double>(), -0.5, 0.1) << sm;
    ASSERT_EQ(f["values"].size(), 3u);
    EXPECT_EQ(f["values"][0]["points"], 0) << sm;
    EXPECT_NEAR(f["values"][2]["slope"].get<double>(), -0.5, 0.1) << sm;
    EXPECT_TRUE(f.contains("error"));
  }
  // Each point has the bits of a run at its count.
  Proc r = run_strata("run " + cfg.string() + " --samples 300000 --sampler stratified -q --out " +
                      (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto res = read_json(dir / "run" / "moments.json");
  const auto& p = j["points"][3];
  ASSERT_EQ(p["sampler"], "stratified");
  ASSERT_EQ(p["samples"], 300000);
  EXPECT_EQ(p["estimate"], res["estimate"]);
  EXPECT_EQ(p["stderr"], res["stderr"]);
  EXPECT_EQ(p["covariance"], res["covariance"]);
  Proc printed = run_strata(args.substr(0, args.size() - 3) + " --out " + (dir / "p").string());
  EXPECT_NE(printed.out.find("(of 3 components; each one's from"), std::string::npos)
      << printed.out;

  // Sharded, then merged: the same points.
  Proc m = shard_and_merge(args, 2, dir, dir / "merged");
  ASSERT_EQ(m.status, 0) << m.err;
  const auto b = read_json(dir / "merged" / "moments.sweep.json");
  ASSERT_EQ(b["points"].size(), j["points"].size());
  for (std::size_t i = 0; i < j["points"].size(); ++i)
    for (const char* k : {"sampler", "samples", "batches", "estimate", "stderr", "covariance"})
      EXPECT_EQ(j["points"][i][k], b["points"][i][k]) << i << " " << k;
}

TEST_F(Cli, VegasIsNoSamplerOfAVectorSweep) {
  const auto cfg = write("m.toml", kMoments);
  Proc s = run_strata("sweep " + cfg.string() + " --samples 1e4:1e5:x10 --sampler plain,vegas --out " +
                      out.string());
  EXPECT_EQ(s.status, 2);
  EXPECT_NE(s.err.find("is vector-valued, which vegas does not run yet"), std::string::npos)
      << s.err;
  EXPECT_EQ(files_in_out(), 0u);
}

}  // namespace
