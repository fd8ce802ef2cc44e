// Grid jobs through `strata run`: the grid's CSV and JSON beside the
// result, shards that merge to the bits of a whole run, and each kind of
// bad grid refused with exit status 2 and nothing written.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <string>
#include <thread>

#include "core/checkpoint.hpp"

#include "cli_support.hpp"

namespace {

using namespace strata::test;

const char* kGrid = R"([[job]]
name = "decay"
dims = 1
integrand = "exp(-a * x[0]) * c"
samples = 200000
batch = 20000
params = { c = 2.0 }

[job.grid]
a = [0.5, 1, 4]
)";

TEST_F(Cli, AGridWritesItsPointsAsCsvAndJson) {
  const auto cfg = write("grid.toml", kGrid);
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("decay: a grid of 3 points, 200000 samples each"), std::string::npos)
      << r.out;
  const auto rows = csv_rows(out / "decay.grid.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"a", "estimate", "stderr", "samples", "converged"}));
  const double as[] = {0.5, 1, 4};
  for (int p = 0; p < 3; ++p) {
    ASSERT_EQ(rows[p + 1].size(), 5u);
    EXPECT_EQ(std::stod(rows[p + 1][0]), as[p]);
    const double exact = 2 * (1 - std::exp(-as[p])) / as[p];
    const double est = std::stod(rows[p + 1][1]), se = std::stod(rows[p + 1][2]);
    EXPECT_LT(std::abs(est - exact), 4 * se) << "a = " << as[p];
    EXPECT_EQ(rows[p + 1][3], "200000");
  }
  const auto g = read_json(out / "decay.grid.json");
  ASSERT_EQ(g["points"].size(), 3u);
  EXPECT_EQ(g["points"][1]["params"]["a"], 1.0);
  EXPECT_EQ(g["points"][2]["estimate"].get<double>(), std::stod(rows[3][1]));
  EXPECT_EQ(g["common_random_numbers"], false);
  const auto res = read_json(out / "decay.json");
  EXPECT_EQ(res["grid"]["points"], 3);
  EXPECT_EQ(res["grid"]["csv"], "decay.grid.csv");
  EXPECT_EQ(res["samples"], 600000);
  EXPECT_TRUE(res["estimate"].is_null());
}

TEST_F(Cli, GridShardsMergeToTheWholeRunsBits) {
  const auto cfg = write("grid.toml", kGrid);
  ASSERT_EQ(run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string()).status, 0);
  std::string parts;
  for (int i = 0; i < 4; ++i) {
    const auto d = dir / ("part" + std::to_string(i));
    Proc r = run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) +
                        "/4 --out " + d.string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_FALSE(std::filesystem::exists(d / "decay.grid.csv"));  // a shard's is partial
    parts += d.string() + " ";
  }
  Proc m = run_strata("merge " + parts + "--out " + (dir / "merged").string());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_EQ(read_text(dir / "merged" / "decay.grid.csv"), read_text(dir / "whole" / "decay.grid.csv"));
  auto a = read_json(dir / "merged" / "decay.grid.json"), b = read_json(dir / "whole" / "decay.grid.json");
  EXPECT_EQ(a, b);
}

TEST_F(Cli, AGridStoppedBySigintResumesToTheWholeRunsBits) {
  // About a second of sampling over 4 points, checkpointed as it goes.
  const auto cfg = write("long.toml", R"toml([[job]]
name = "long"
dims = 3
integrand = "x[0] * x[1] + sin(w * x[2])"
samples = 7.5e7
precision = "single"
[job.grid]
w = [1, 2, 3, 4]
)toml");
  auto c = start_strata("run " + cfg.string() + " --checkpoint-every 0.01 --out " + out.string(),
                        dir);
  const auto ck = strata::checkpoint_path(out, "long");
  for (int i = 0; i < 3000 && !std::filesystem::exists(ck); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(std::filesystem::exists(ck)) << "no checkpoint appeared";
  ::kill(c.pid, SIGINT);
  Proc p = wait_for(c);
  ASSERT_EQ(p.status, 130) << p.err;
  EXPECT_FALSE(std::filesystem::exists(out / "long.grid.csv"));
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("resuming from its checkpoint"), std::string::npos) << r.out;
  Proc w = run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string());
  ASSERT_EQ(w.status, 0) << w.err;
  EXPECT_EQ(read_text(out / "long.grid.csv"), read_text(dir / "whole" / "long.grid.csv"));
}

TEST_F(Cli, AGridWithATargetStopsEachPointAndResumesPastThoseThatMetIt) {
  // The first point meets its target in a few million samples; the second
  // runs on to its ceiling. Stopped at its time limit inside the second,
  // the checkpoint holds a first point of fewer batches than its ceiling,
  // which resumes (and is not run again) to the whole run's bits.
  const auto cfg = write("target.toml", R"toml([[job]]
name = "t"
dims = 1
integrand = "exp(-a * x[0])"
samples = 6e8
batch = 100000
sampler = "plain"
target_rel_error = 1e-4
[job.grid]
a = [0.5, 64]
)toml");
  // Built (and cached) first: the time limit bounds a build too, and a cold
  // compile on a busy machine takes longer than it.
  ASSERT_EQ(run_strata("check " + cfg.string()).status, 0);
  Proc t = run_strata("run " + cfg.string() + " --checkpoint-every 0.01 --time-limit 0.4 --out " +
                      out.string());
  ASSERT_EQ(t.status, 1) << t.err;
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("resuming from its checkpoint"), std::string::npos) << r.out;
  Proc w = run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string());
  ASSERT_EQ(w.status, 0) << w.err;
  EXPECT_EQ(read_text(out / "t.grid.csv"), read_text(dir / "whole" / "t.grid.csv"));
  const auto rows = csv_rows(out / "t.grid.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][4], "true");
  EXPECT_EQ(rows[2][4], "false");
  EXPECT_LT(std::stod(rows[1][3]), 6e8);
  EXPECT_EQ(rows[2][3], "600000000");
  const auto res = read_json(out / "t.json");
  EXPECT_EQ(res["converged"], false);
  EXPECT_NE(res["warnings"].dump().find("1 of the grid's 2 points did not reach the target"),
            std::string::npos)
      << res["warnings"];
}

TEST_F(Cli, AGridFromACsvFileRunsItsRows) {
  write("points.csv", "b, a\n1, 0.5\n2,4\n");
  const auto cfg =
      write("csv.toml", "[[job]]\nname = \"rows\"\ndims = 1\nintegrand = \"exp(-a * x[0]) * b\"\n"
                        "samples = 100000\n[job.grid]\nfile = \"points.csv\"\n");
  Proc r = run_strata("run " + cfg.string() + " -q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = csv_rows(out / "rows.grid.csv");
  ASSERT_EQ(rows.size(), 3u);
  // The grid's columns in name order; the rows in the file's.
  EXPECT_EQ(rows[0][0], "a");
  EXPECT_EQ(rows[0][1], "b");
  EXPECT_EQ(std::stod(rows[2][0]), 4);
  EXPECT_EQ(std::stod(rows[2][1]), 2);
}

TEST_F(Cli, CompareRefusesAGridForNow) {
  const auto cfg = write("grid.toml", kGrid);
  Proc c = run_strata("compare " + cfg.string());
  EXPECT_NE(c.status, 0);
  EXPECT_NE(c.err.find("is a grid of integrals, which strata compare does not take yet"),
            std::string::npos)
      << c.err;
}

TEST_F(Cli, AGridSweepHasEveryPointAtEachCountWithARunsBits) {
  const auto cfg = write("g.toml", "[[job]]\nname = \"g\"\ndims = 1\n"
                                   "integrand = \"exp(-a * x[0])\"\nsamples = 1000\n"
                                   "[job.grid]\na = [0.5, 1, 4]\n");
  const std::size_t g = 3;
  const std::string args = "sweep " + cfg.string() + " --samples 16384,131072,1048576 --sampler plain,sobol -q";
  Proc s = run_strata(args + " --out " + out.string());
  ASSERT_EQ(s.status, 0) << s.err;
  const auto j = read_json(out / "g.sweep.json");
  const std::size_t points = j["grid_points"].get<std::size_t>();
  ASSERT_EQ(points, g);
  const auto rows = csv_rows(out / "g.sweep.csv");
  ASSERT_EQ(rows.size(), 1 + 2 * 3 * points);  // samplers, counts, grid points
  EXPECT_EQ(rows[0][4], "a");
  EXPECT_EQ(rows[0][5], "estimate");
  ASSERT_EQ(j["points"].size(), 6u);
  EXPECT_EQ(j["points"][5]["grid"].size(), points);
  // The median error over the points falls as N^-1/2 under plain.
  EXPECT_NEAR(j["fits"]["plain"]["slope"].get<double>(), -0.5, 0.15);
  ASSERT_EQ(j["fits"]["plain"]["values"].size(), points);
  // A point of the sweep is `strata run --samples N` of the grid.
  Proc r = run_strata("run " + cfg.string() + " --samples 131072 --sampler sobol -q --out " +
                      (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto grid = read_json(dir / "run" / "g.grid.json");
  const auto& p = j["points"][4];
  ASSERT_EQ(p["sampler"], "sobol");
  ASSERT_EQ(p["samples"], 131072);
  EXPECT_EQ(p["grid"], grid["points"]);

  Proc m = shard_and_merge(args, 3, dir, dir / "merged");
  ASSERT_EQ(m.status, 0) << m.err;
  const auto b = read_json(dir / "merged" / "g.sweep.json");
  ASSERT_EQ(b["points"].size(), j["points"].size());
  for (std::size_t i = 0; i < j["points"].size(); ++i)
    EXPECT_EQ(j["points"][i]["grid"], b["points"][i]["grid"]) << i;
}

TEST_F(Cli, AGridSweepKeepsTheConfigsBatch) {
  const auto cfg = write("gb.toml", "[[job]]\nname = \"gb\"\ndims = 1\n"
                                    "integrand = \"exp(-a * x[0])\"\nsamples = 8192\n"
                                    "batch = 4096\nsampler = \"stratified\"\n"
                                    "[job.grid]\na = [1, 2]\n");
  Proc s = run_strata("sweep " + cfg.string() + " --samples 8192,65536 -q --out " + out.string());
  ASSERT_EQ(s.status, 0) << s.err;
  const auto j = read_json(out / "gb.sweep.json");
  ASSERT_EQ(j["points"].size(), 2u);
  for (const auto& p : j["points"]) EXPECT_EQ(p["batch"], 4096) << p.dump();
  EXPECT_EQ(j["points"][1]["batches"], 16);  // each point's
  Proc r = run_strata("run " + cfg.string() + " --samples 65536 -q --out " + (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(j["points"][1]["grid"], read_json(dir / "run" / "gb.grid.json")["points"]);
}

TEST_F(Cli, AGridLargerThanTheDevicesConstantBufferRunsFromGlobalMemory) {
  // 100 000 points of 3 doubles: 2.4 MB, over PoCL's 512 KiB of constant
  // buffer; its rows of reals go to global memory, every point its own.
  const auto cfg = write("big.toml", "[[job]]\nname = \"big\"\ndims = 1\n"
                                     "integrand = \"exp(-a * x[0])\"\nsamples = 256\n"
                                     "sampler = \"plain\"\n[job.grid]\na = \"1:100000:+1\"\n");
  Proc r = run_strata("run " + cfg.string() + " -q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = csv_rows(out / "big.grid.csv");
  ASSERT_EQ(rows.size(), 100001u);
  EXPECT_EQ(std::stod(rows[100000][0]), 100000);
  // Where 256 samples resolve exp(-a x) (it narrows to 1/a).
  for (std::size_t p : {std::size_t{0}, std::size_t{1}, std::size_t{9}}) {
    const double a = std::stod(rows[p + 1][0]);
    EXPECT_EQ(a, static_cast<double>(p + 1));
    const double exact = (1 - std::exp(-a)) / a;
    EXPECT_LT(std::abs(std::stod(rows[p + 1][1]) - exact), 5 * std::stod(rows[p + 1][2]))
        << "a = " << a;
  }
}

struct BadGrid {
  const char* what;
  const char* body;    // after the job's head
  const char* csv;     // points.csv, or nullptr
  const char* expect;  // in the message
};

class BadGrids : public Cli, public ::testing::WithParamInterface<BadGrid> {};

TEST_P(BadGrids, AreRefusedAndNothingIsWritten) {
  const BadGrid& b = GetParam();
  if (b.csv) write("points.csv", b.csv);
  const auto cfg = write("bad.toml", std::string("[[job]]\nname = \"bad\"\ndims = 1\n"
                                                 "integrand = \"exp(-a * x[0])\"\n"
                                                 "samples = 100000\n") +
                                         b.body);
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(b.expect), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.toml:"), std::string::npos) << r.err;
  EXPECT_EQ(files_in_out(), 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadGrids,
    ::testing::Values(
        BadGrid{"unused", "[job.grid]\na = [1]\nz = [1, 2]\n", nullptr, "does not use 'z'"},
        BadGrid{"both", "params = { a = 1.0 }\n[job.grid]\na = [1, 2]\n", nullptr,
                "also in params"},
        BadGrid{"empty", "[job.grid]\na = []\n", nullptr, "is empty"},
        BadGrid{"backwards", "[job.grid]\na = \"5:1:+1\"\n", nullptr, "hi is below lo"},
        BadGrid{"no_step", "[job.grid]\na = \"1:5:+0\"\n", nullptr, "step above 0"},
        BadGrid{"not_range", "[job.grid]\na = \"1:5\"\n", nullptr, "is not a range"},
        BadGrid{"not_number", "[job.grid]\na = [1, \"two\"]\n", nullptr, "finite number"},
        BadGrid{"csv_column", "[job.grid]\nfile = \"points.csv\"\n", "a,b\n1,2\n3\n",
                "points.csv:3: a row of 1 values"},
        BadGrid{"csv_number", "[job.grid]\nfile = \"points.csv\"\n", "a\n1\nx\n",
                "points.csv:3: 'x' under 'a'"},
        BadGrid{"csv_missing", "[job.grid]\nfile = \"nowhere.csv\"\n", nullptr, "cannot read"},
        BadGrid{"vegas", "sampler = \"vegas\"\n[job.grid]\na = [1, 2]\n", nullptr,
                "vegas (a map per point) is not supported yet"},
        BadGrid{"crn_alone", "params = { a = 1.0 }\ncommon_random_numbers = true\n", nullptr,
                "a job with a [job.grid]"}),
    [](const auto& info) { return std::string(info.param.what); });

}  // namespace
