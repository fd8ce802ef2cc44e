// Sweeps over sample counts through `strata sweep`: the files a sweep
// leaves, its fitted slopes, that each point is the run it stands for, and
// that a sharded sweep merges into the unsharded one.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "cli_support.hpp"

namespace {

using namespace strata::test;

// A smooth 1-d integrand: stratified sampling with N/16 per batch converges
// as N^-1.5, scrambled Sobol' points faster still, plain Monte Carlo as
// N^-0.5.
const char* kSmooth = R"toml([[job]]
name = "smooth"
dims = 1
integrand = "exp(x[0])"
exact = 1.718281828459045
)toml";

TEST_F(Cli, SweepWritesCsvJsonAndSvgWithHonestSlopes) {
  auto cfg = write("smooth.toml", kSmooth);
  Proc r = run_strata("sweep " + cfg.string() +
                      " --samples 1e3:1e7:x10 --sampler plain,stratified,sobol --seed 3 --out " +
                      out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = csv_rows(out / "smooth.sweep.csv");
  ASSERT_EQ(rows.size(), 16u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"sampler", "samples", "batch", "batches", "estimate",
                                               "stderr", "error", "seconds"}));
  EXPECT_EQ(rows[1][0], "plain");
  EXPECT_EQ(rows[1][1], "1000");
  EXPECT_EQ(rows[10][0], "stratified");
  EXPECT_EQ(rows[10][1], "10000000");
  EXPECT_EQ(rows[15][0], "sobol");
  EXPECT_EQ(rows[15][1], "9961472") << "sobol runs whole batches of 2^19";
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double est = std::stod(rows[i][4]), se = std::stod(rows[i][5]),
                 err = std::stod(rows[i][6]);
    EXPECT_DOUBLE_EQ(err, est - 1.718281828459045);
    EXPECT_LT(std::abs(err), 5 * se + 1e-14) << "row " << i;  // + rounding of exact
  }

  const auto j = read_json(out / "smooth.sweep.json");
  const auto& plain = j["fits"]["plain"];
  const auto& strat = j["fits"]["stratified"];
  EXPECT_NEAR(plain["slope"].get<double>(), -0.5, 0.03) << plain;
  EXPECT_NEAR(strat["slope"].get<double>(), -1.5, 0.15) << strat;
  EXPECT_LT(j["fits"]["sobol"]["slope"].get<double>(), -1.2) << j["fits"]["sobol"];
  EXPECT_GT(plain["slope_stderr"].get<double>(), 0);
  EXPECT_EQ(plain["points"], 5);
  EXPECT_TRUE(strat.contains("error"));
  EXPECT_EQ(j["points"].size(), 15u);

  const fs::path svg = out / "smooth.sweep.svg";
  const std::string check =
      "python3 -c \"import sys,xml.etree.ElementTree as E; r=E.parse(sys.argv[1]).getroot(); "
      "sys.exit(0 if r.tag.endswith('svg') else 1)\" " +
      svg.string();
  EXPECT_EQ(std::system(check.c_str()), 0) << "not a valid SVG: " << svg;
  const std::string text = read_text(svg);
  for (const char* label :
       {"plain: stderr", "stratified: |error|", "N^-1/2 reference", "samples N"})
    EXPECT_NE(text.find(label), std::string::npos) << label;
}

// Each point has the bits of the `strata run` it stands for: stratified points
// with their own default batch, plain points with the sweep's shared batch,
// and with a batch the config fixes, both samplers extend one stream.
TEST_F(Cli, EachSweepPointIsTheRunItStandsFor) {
  for (const std::string extra : {std::string(""), std::string("batch = 700\n")}) {
    fs::remove_all(out);
    auto cfg = write("smooth.toml", std::string(kSmooth) + extra);
    Proc r = run_strata("sweep " + cfg.string() + " --samples 2e4,55555,3e5 --sampler " +
                        "stratified,plain -q --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = read_json(out / "smooth.sweep.json");
    for (const auto& p : j["points"]) {
      const std::string sampler = p["sampler"];
      const auto n = p["samples"].get<std::uint64_t>();
      auto one = write("one.toml", std::string(kSmooth) + "batch = " +
                                       std::to_string(p["batch"].get<std::uint64_t>()) +
                                       "\nsampler = \"" + sampler + "\"\n");
      const fs::path o = dir / ("one-" + sampler + std::to_string(n));
      Proc run = run_strata("run " + one.string() + " -q --samples " + std::to_string(n) +
                            " --out " + o.string());
      ASSERT_EQ(run.status, 0) << run.err;
      const auto res = read_json(o / "smooth.json");
      EXPECT_EQ(p["estimate"], res["estimate"]) << sampler << " N=" << n << " " << extra;
      EXPECT_EQ(p["stderr"], res["stderr"]) << sampler << " N=" << n << " " << extra;
      EXPECT_EQ(p["batches"], res["batches"]);
    }
  }
}

TEST_F(Cli, SweepTableInTheConfig) {
  auto cfg = write("t.toml", std::string(kSmooth) +
                                 "sweep = { samples = \"1e3:1e5:x10\", samplers = [\"plain\"] }\n");
  Proc r = run_strata("sweep " + cfg.string() + " -q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = read_json(out / "smooth.sweep.json");
  EXPECT_EQ(j["samples"], (std::vector<std::uint64_t>{1000, 10000, 100000}));
  EXPECT_EQ(j["points"].size(), 3u);
  // `strata run` of the same config runs its largest point.
  Proc run = run_strata("run " + cfg.string() + " -q --out " + out.string());
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(read_json(out / "smooth.json")["samples"], 100000);

  auto bad = write("bad.toml",
                   std::string(kSmooth) + "sweep = { samples = \"1e5:1e3:x10\", samplerz = 1 }\n");
  Proc b = run_strata("sweep " + bad.string() + " --out " + out.string());
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.err.find("job[0].sweep.samples"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("did you mean 'samplers'"), std::string::npos) << b.err;
}

// As with run: a bad config, or a job that cannot be swept, stops everything
// unless --keep-going, which sweeps the others and exits 1.
TEST_F(Cli, SweepKeepsGoingPastBadConfigsWhenAsked) {
  auto good = write("smooth.toml", kSmooth);
  auto bad = write("bad.toml", "[[job]]\nname = \"bad\"\ndims = 0\nintegrand = \"x[0]\"\n");
  auto target = write("target.toml",
                      "[[job]]\nname = \"tgt\"\ndims = 1\nintegrand = \"x[0]\"\n"
                      "target_rel_error = 1e-3\nsamples = 1e6\n");
  const std::string args = "sweep " + good.string() + " " + bad.string() + " " + target.string() +
                           " --samples 1e3,1e4 -q --out " + out.string();
  Proc refused = run_strata(args);
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find("--keep-going"), std::string::npos) << refused.err;
  EXPECT_EQ(files_in_out(), 0u);
  Proc kept = run_strata(args + " --keep-going");
  EXPECT_EQ(kept.status, 1) << kept.err;
  EXPECT_NE(kept.err.find("job[0].dims"), std::string::npos) << kept.err;
  EXPECT_NE(kept.err.find("target error"), std::string::npos) << kept.err;
  EXPECT_TRUE(fs::exists(out / "smooth.sweep.json"));
  EXPECT_FALSE(fs::exists(out / "tgt.sweep.json"));
}

// As a run of the job fails: squares of 1e155 overflow double, so the
// points' standard error is not a finite number. The other job's sweep is
// written; nothing of this one's.
TEST_F(Cli, ASweepPointThatIsNotFiniteFailsItsJob) {
  auto big = write("big.toml",
                   "[[job]]\nname = \"big\"\ndims = 1\nintegrand = \"1e155\"\nsampler = \"plain\"\n");
  auto good = write("smooth.toml", kSmooth);
  for (const std::string sampler : {"plain", "plain,stratified"}) {
    fs::remove_all(out);
    Proc p = run_strata("sweep " + big.string() + " " + good.string() +
                        " --samples 1e3,1e4 --sampler " + sampler + " --out " + out.string());
    EXPECT_EQ(p.status, 1) << p.out << p.err;
    EXPECT_NE(p.err.find("sweep of job 'big' failed: its plain point at 1000 samples: the "
                         "standard error is not a finite number"),
              std::string::npos)
        << p.err;
    EXPECT_NE(p.err.find("overflow double"), std::string::npos) << p.err;
    for (const char* ext : {".csv", ".json", ".svg"})
      EXPECT_FALSE(fs::exists(out / (std::string("big.sweep") + ext))) << ext;
    EXPECT_TRUE(fs::exists(out / "smooth.sweep.json"));
  }
}

TEST_F(Cli, SweepRefusesWhatItCannotRun) {
  auto cfg = write("s.toml", std::string(kSmooth) + "samples = 1000\n");
  Proc none = run_strata("sweep " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("no sample counts to sweep over"), std::string::npos) << none.err;
  Proc list = run_strata("sweep " + cfg.string() + " --samples 1e3:1e2:x10 --out " + out.string());
  EXPECT_EQ(list.status, 2);
  Proc sampler = run_strata("sweep " + cfg.string() + " --samples 1e3 --sampler plain,sobolx");
  EXPECT_EQ(sampler.status, 2);
  EXPECT_NE(sampler.err.find("unknown sampler 'sobolx'"), std::string::npos) << sampler.err;
  auto fixed = write("f.toml", std::string(kSmooth) + "batch = 800\n");
  Proc few = run_strata("sweep " + fixed.string() +
                        " --samples 800,1e4 --sampler stratified --out " + out.string());
  EXPECT_EQ(few.status, 2);
  EXPECT_NE(few.err.find("fewer than 2 batches"), std::string::npos) << few.err;
  // A render's spp past what its kernel counts (2^32 - 1).
  auto render = write("r.toml", R"toml([[job]]
name = "r"
type = "render"
width = 4
height = 4
spp = 4
[job.camera]
origin = [0, 0, 4]
target = [0, 0, 0]
[job.materials.white]
type = "diffuse"
[[job.shapes]]
type = "sphere"
material = "white"
)toml");
  Proc spp = run_strata("sweep " + render.string() + " --spp 1,5e9 --out " + out.string());
  EXPECT_EQ(spp.status, 2) << spp.err;
  EXPECT_NE(spp.err.find("r.toml:6: job[0].spp: from --spp"), std::string::npos) << spp.err;
  EXPECT_NE(spp.err.find("the limit is 4294967295"), std::string::npos) << spp.err;
  EXPECT_EQ(files_in_out(), 0u);
}

TEST_F(Cli, ShardedSweepMergesIntoTheUnshardedOne) {
  auto cfg = write("smooth.toml", kSmooth);
  const std::string args =
      "sweep " + cfg.string() + " --samples 1e3,3e4,1e5,333333 --sampler plain,stratified -q";
  ASSERT_EQ(run_strata(args + " --out " + (dir / "whole").string()).status, 0);
  std::string parts;
  for (int i = 0; i < 3; ++i) {
    const fs::path d = dir / ("part" + std::to_string(i));
    Proc r = run_strata(args + " --shard " + std::to_string(i) + "/3 --out " + d.string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(read_json(d / "smooth.sweep.json")["partial"].get<bool>());
    parts += d.string() + " ";
  }
  Proc m = run_strata("merge " + parts + "--out " + (dir / "merged").string());
  ASSERT_EQ(m.status, 0) << m.err;
  const auto a = read_json(dir / "whole" / "smooth.sweep.json");
  const auto b = read_json(dir / "merged" / "smooth.sweep.json");
  ASSERT_EQ(a["points"].size(), b["points"].size());
  for (std::size_t i = 0; i < a["points"].size(); ++i)
    for (const char* k : {"sampler", "samples", "batch", "batches", "estimate", "stderr", "error"})
      EXPECT_EQ(a["points"][i][k], b["points"][i][k]) << i << " " << k;
  EXPECT_EQ(a["fits"]["plain"]["slope"], b["fits"]["plain"]["slope"]);
  EXPECT_TRUE(fs::exists(dir / "merged" / "smooth.sweep.svg"));
  EXPECT_TRUE(fs::exists(dir / "merged" / "smooth.sweep.csv"));

  // A shard will not write over another shard's part, nor over a whole sweep.
  Proc clobber = run_strata(args + " --shard 1/3 --out " + (dir / "part0").string());
  EXPECT_EQ(clobber.status, 2);
  EXPECT_NE(clobber.err.find("its own --out directory"), std::string::npos) << clobber.err;
  Proc over = run_strata(args + " --shard 0/3 --out " + (dir / "whole").string());
  EXPECT_EQ(over.status, 2);
  EXPECT_TRUE(read_json(dir / "whole" / "smooth.sweep.json").contains("fits"));

  Proc missing =
      run_strata("merge " + (dir / "part0").string() + " --out " + (dir / "m2").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("missing shard"), std::string::npos) << missing.err;
}

}  // namespace
