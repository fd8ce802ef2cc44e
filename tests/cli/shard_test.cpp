// Shards: partial results that `strata merge` joins into exactly the result
// of an unsharded run, and refuses to join when shards are missing, repeated
// or of another config.
#include <gtest/gtest.h>

#include <string>

#include "cli_support.hpp"

namespace {

using namespace strata::test;

// Two jobs: stratified (its 1234567 samples run as 24 whole batches), and
// plain with a short last batch.
const char* kJobs = R"([[job]]
name = "strat"
dims = 2
integrand = "exp(x[0]) * x[1]"
samples = 1234567
batch = 50000
exact = 0.8591409142295225

[[job]]
name = "flat"
dims = 4
integrand = "x[0] + x[1] * x[2] - x[3]"
samples = 999999
sampler = "plain"
)";

class Shards : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    cfg = write("jobs.toml", kJobs);
    Proc r = run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  fs::path shard(int i, int n, const std::string& extra = "") {
    const fs::path d = dir / ("part" + std::to_string(i) + "of" + std::to_string(n) + extra);
    Proc r = run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) + "/" +
                        std::to_string(n) + extra + " --out " + d.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return d;
  }
  fs::path cfg;
};

TEST_F(Shards, MergedShardsEqualTheUnshardedRunBitForBit) {
  for (int n : {1, 3, 7}) {
    std::string parts;
    for (int i = 0; i < n; ++i) parts += shard(i, n).string() + " ";
    const fs::path merged = dir / ("merged" + std::to_string(n));
    Proc m = run_strata("merge " + parts + "--out " + merged.string());
    ASSERT_EQ(m.status, 0) << m.err;
    for (const char* name : {"strat", "flat"}) {
      const auto whole = read_json(dir / "whole" / (std::string(name) + ".json"));
      const auto joined = read_json(merged / (std::string(name) + ".json"));
      EXPECT_EQ(numbers_of(joined), numbers_of(whole)) << name << " from " << n << " shards";
      EXPECT_FALSE(joined.contains("partial"));
      EXPECT_EQ(joined["merged_shards"], n);
    }
  }
}

TEST_F(Shards, APartialResultSaysWhatItCovers) {
  const auto p = read_json(shard(1, 3) / "strat.json");
  EXPECT_EQ(p["partial"], true);
  EXPECT_EQ(p["shard"]["index"], 1);
  EXPECT_EQ(p["shard"]["count"], 3);
  // 1234567 samples round down to 24 whole batches: [0,8) [8,16) [16,24).
  EXPECT_EQ(p["samples"], 1200000);
  EXPECT_EQ(p["shard"]["first_batch"], 8);
  EXPECT_EQ(p["shard"]["end_batch"], 16);
  EXPECT_EQ(p["records"].size(), 8u);
}

TEST_F(Shards, MergeRefusesMissingRepeatedAndForeignShards) {
  const auto a = shard(0, 3), b = shard(1, 3), c = shard(2, 3);
  const fs::path merged = dir / "merged";
  Proc missing = run_strata("merge " + a.string() + " " + c.string() + " --out " + merged.string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("missing shard 1 of 3"), std::string::npos) << missing.err;

  // Shard 1 again, from a second run into another directory.
  const fs::path again = dir / "again";
  ASSERT_EQ(run_strata("run " + cfg.string() + " -q --shard 1/3 --out " + again.string()).status,
            0);
  Proc twice = run_strata("merge " + a.string() + " " + b.string() + " " + again.string() + " " +
                          c.string() + " --out " + merged.string());
  EXPECT_EQ(twice.status, 2);
  EXPECT_NE(twice.err.find("more than once"), std::string::npos) << twice.err;

  const fs::path seeded = dir / "seeded";
  ASSERT_EQ(run_strata("run " + cfg.string() + " -q --seed 5 --shard 1/3 --out " + seeded.string())
                .status,
            0);
  Proc foreign = run_strata("merge " + a.string() + " " + seeded.string() + " " + c.string() +
                            " --out " + merged.string());
  EXPECT_EQ(foreign.status, 2);
  EXPECT_NE(foreign.err.find("different configs"), std::string::npos) << foreign.err;
  EXPECT_FALSE(fs::exists(merged / "strat.json")) << "a refused merge wrote a result";

  Proc mixed =
      run_strata("merge " + a.string() + " " + shard(1, 2).string() + " --out " + merged.string());
  EXPECT_EQ(mixed.status, 2);
  EXPECT_NE(mixed.err.find("shards but"), std::string::npos) << mixed.err;
}

TEST_F(Shards, AShardWillNotReplaceAnotherShardsPartial) {
  const auto a = shard(0, 2);
  Proc r = run_strata("run " + cfg.string() + " --shard 1/2 --out " + a.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("its own --out directory"), std::string::npos) << r.err;
  EXPECT_EQ(read_json(a / "strat.json")["shard"]["index"], 0);
}

TEST_F(Shards, MergeRefusesAnOrdinaryResult) {
  Proc r = run_strata("merge " + (dir / "whole" / "strat.json").string() + " --out " +
                      (dir / "m").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not a partial result"), std::string::npos) << r.err;
}

// Each shard's moments are finite, but the sum of their squared deviations
// is not: half the values are 2.4e153, so 50 samples' sum is about 7e307
// and four shards' is past double's 1.8e308. The merge fails the job as the
// unsharded run does, and writes nothing.
TEST_F(Cli, AMergeWhoseMomentsOverflowFailsItsJobAndWritesNothing) {
  const auto cfg = write("big.toml", R"toml([[job]]
name = "big"
dims = 1
integrand = "x[0] < 0.5 ? 2.4e153 : 0"
sampler = "plain"
samples = 200
batch = 50
)toml");
  std::string parts;
  for (int i = 0; i < 4; ++i) {
    const fs::path d = dir / ("p" + std::to_string(i));
    Proc r = run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) + "/4 --out " +
                        d.string());
    ASSERT_EQ(r.status, 0) << r.err;
    const auto partial = read_json(d / "big.json");
    ASSERT_TRUE(partial["stderr"].is_number()) << partial.dump();
    parts += d.string() + " ";
  }
  Proc m = run_strata("merge " + parts + "--out " + (dir / "m").string());
  EXPECT_EQ(m.status, 1) << m.out << m.err;
  EXPECT_NE(m.err.find("job 'big': the standard error is not a finite number"),
            std::string::npos)
      << m.err;
  EXPECT_NE(m.err.find("overflow double"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(dir / "m" / "big.json"));
  Proc whole = run_strata("run " + cfg.string() + " -q --out " + (dir / "w").string());
  EXPECT_EQ(whole.status, 1) << whole.err;
  EXPECT_FALSE(fs::exists(dir / "w" / "big.json"));
}

}  // namespace
