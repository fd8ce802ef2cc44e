// What `strata merge` and a resumed `strata run` take on trust: nothing. A
// partial result is sealed by a checksum and its name must be its job's, a
// valid job name; a checkpoint or partial whose checksum was recomputed
// after an edit is still refused when what it holds cannot be (batches out
// of range, more samples than drawn, NaN moments). A refusal exits 2 and
// writes nothing, anywhere. Resumes are counted even for runs killed
// before their next save.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <thread>

#include "cli_support.hpp"
#include "core/checkpoint.hpp"
#include "core/exact_json.hpp"
#include "core/hash.hpp"
#include "core/tallies.hpp"
#include "kernels/common/shared.h"
#include "run/sweep.hpp"
#include "strata/config.hpp"

namespace strata {
namespace {

using test::Proc;
using test::read_json;
using test::run_strata;
namespace fs = std::filesystem;

// Every file under `root` with its size and contents' hash: a refused
// command must leave this unchanged.
std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const std::string rel = fs::relative(e.path(), root).string();
    files[rel] = e.is_regular_file() ? hex64(fnv1a64(test::read_text(e.path()))) : "dir";
  }
  return files;
}

void write_json(const fs::path& p, const nlohmann::json& j) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << j.dump(2) << "\n";
}

// 1234567 samples in batches of 50000: 24 whole batches (the samples are
// rounded down, with a warning), 12 in each of two shards.
const char* kJob = R"([[job]]
name = "strat"
dims = 2
integrand = "exp(x[0]) * x[1]"
samples = 1234567
batch = 50000
)";

// Two shards' partial results (of a run or a sweep) and merges of edited
// copies of them.
class Partials : public test::Cli {
 protected:
  // Runs `command` as shard 0/2 and 1/2, each into its own out dir, and
  // reads each shard's `name` there.
  void shard_both(const std::string& command, const std::string& name) {
    file = name;
    for (int i = 0; i < 2; ++i) {
      Proc r = run_strata(command + " --shard " + std::to_string(i) + "/2 --out " +
                          (dir / ("s" + std::to_string(i))).string());
      ASSERT_EQ(r.status, 0) << r.err;
    }
    part0 = read_json(dir / "s0" / file);
    part1 = read_json(dir / "s1" / file);
  }
  // Merges `edited` (in place of shard 0's partial, sealed again unless
  // `reseal` is false) with shard 1's (or with `edited1` in its place);
  // expects a refusal naming the file and `why`, and nothing written
  // anywhere under the scratch dir.
  void expect_refused(nlohmann::json edited, const std::string& why, bool reseal = true,
                      std::optional<nlohmann::json> edited1 = std::nullopt) {
    if (reseal) seal_json(edited);
    const fs::path bad = dir / "bad" / file;
    write_json(bad, edited);
    fs::path other = dir / "s1";
    if (edited1) {
      if (reseal) seal_json(*edited1);
      other = dir / "bad1" / file;
      write_json(other, *edited1);
    }
    const auto before = tree(dir);
    // Deep enough that "../../x" would still land inside the scratch dir.
    const fs::path merged = dir / "deep" / "er" / "out";
    Proc m = run_strata("merge " + bad.string() + " " + other.string() + " --out " +
                        merged.string());
    EXPECT_EQ(m.status, 2) << m.err;
    EXPECT_NE(m.err.find(bad.string() + ": "), std::string::npos) << m.err;
    EXPECT_NE(m.err.find(why), std::string::npos) << m.err;
    EXPECT_NE(m.err.find("nothing was merged"), std::string::npos) << m.err;
    EXPECT_EQ(tree(dir), before) << "a refused merge wrote something";
    fs::remove_all(dir / "bad");
    fs::remove_all(dir / "bad1");
  }
  fs::path cfg;
  std::string file;  // a shard's partial, in its out dir
  nlohmann::json part0, part1;
};

class MergeIntegrity : public Partials {
 protected:
  void SetUp() override {
    Cli::SetUp();
    cfg = write("jobs.toml", kJob);
    shard_both("run " + cfg.string() + " -q", "strat.json");
  }
};

TEST_F(MergeIntegrity, APartialIsSealedAndItsCopyMerges) {
  ASSERT_TRUE(part0.contains("checksum"));
  EXPECT_EQ(seal_of(part0), Seal::Intact);
  // Read and written again with the same content: still intact, and merged.
  write_json(dir / "copy" / "strat.json", part0);
  Proc m = run_strata("merge " + (dir / "copy").string() + " " + (dir / "s1").string() +
                      " -q --out " + (dir / "m").string());
  EXPECT_EQ(m.status, 0) << m.err;
  EXPECT_TRUE(fs::exists(dir / "m" / "strat.json"));
}

TEST_F(MergeIntegrity, APartialNamedOtherThanItsJobIsRefusedAndWritesNothing) {
  for (const std::string name : {std::string("../../x"), (dir / "abs").string(), std::string(""),
                                 std::string("other")}) {
    SCOPED_TRACE("name " + name);
    // Both shards renamed alike, as they would merge if the name were taken
    // on trust.
    nlohmann::json j = part0, k = part1;
    j["name"] = k["name"] = name;
    expect_refused(j, "is named \"" + name + "\" but holds job 'strat'", true, k);
    // Not sealed again: the checksum says so first.
    expect_refused(j, "edited or damaged (its checksum does not match its content): rerun shard 0/2",
                   false, k);
  }
}

TEST_F(MergeIntegrity, AJobNamedLikeAPathIsRefusedEvenWithItsHashesRecomputed) {
  nlohmann::json j = part0, k = part1;
  for (nlohmann::json* p : {&j, &k}) {
    (*p)["job"]["name"] = (*p)["name"] = "../../x";
    (*p)["config_hash"] = job_from_resolved((*p)["job"]).hash();
  }
  expect_refused(j, "'../../x' is not a valid job name", true, k);
}

TEST_F(MergeIntegrity, AnEditedRecordIsRefusedWithOrWithoutItsChecksumRecomputed) {
  nlohmann::json j = part0;
  // One digit of batch 3's mean: a finite number like any other, so only
  // the checksum can tell.
  std::string mean = j["records"][3][1];
  mean.back() = mean.back() == '0' ? '1' : '0';
  j["records"][3][1] = mean;
  expect_refused(j, "edited or damaged (its checksum does not match its content): rerun shard 0/2",
                 false);

  j = part0;
  ASSERT_EQ(j["records"][3][0], 50000);
  j["records"][3][0] = 50001;  // one digit of its count
  expect_refused(j, "the record of batch 3 counts 50001 samples used and 0 NaN or Inf, but the "
                    "batch drew 50000");

  j = part0;
  j["records"][5][1] = double_bits(NAN);
  expect_refused(j, "the record of batch 5 has a mean of nan");

  j = part0;
  j["records"][5][2] = double_bits(-1.0);
  expect_refused(j, "the record of batch 5 has a sum of squared deviations of -1");

  j = part0;
  j["records"][0][3] = 7;  // NaN or Inf samples beyond what the batch drew
  expect_refused(j, "the record of batch 0 counts 50000 samples used and 7 NaN or Inf");

  // Batches it does not run, with its records to match.
  j = part0;
  j["shard"]["end_batch"] = 13;
  j["records"].push_back(j["records"][11]);
  expect_refused(j, "it covers batches [0, 13), but shard 0/2 of the job runs [0, 12)");

  j = part0;
  j.erase("checksum");
  expect_refused(j, "it carries no checksum", false);
}

TEST_F(MergeIntegrity, TheMergedResultWarnsAsTheUnshardedRunDoes) {
  ASSERT_EQ(run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string()).status, 0);
  Proc m = run_strata("merge " + (dir / "s0").string() + " " + (dir / "s1").string() +
                      " -q --out " + (dir / "m").string());
  ASSERT_EQ(m.status, 0) << m.err;
  const auto whole = read_json(dir / "whole" / "strat.json");
  const auto merged = read_json(dir / "m" / "strat.json");
  ASSERT_EQ(whole["warnings"].size(), 1u) << whole["warnings"];
  EXPECT_NE(whole["warnings"][0].get<std::string>().find("samples rounded down from 1234567"),
            std::string::npos);
  EXPECT_EQ(merged["warnings"], whole["warnings"]);
}

// 1000000 samples in 10 batches of 100000.
const char* kSmall = R"([[job]]
name = "small"
dims = 2
integrand = "x[0] * x[1]"
samples = 1000000
batch = 100000
)";

class CheckpointIntegrity : public test::Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    cfg = write("small.toml", kSmall);
    job = load_configs({cfg.string()}, {}).at(0);
    fs::create_directories(out);
  }
  // A checkpoint of the job at batch `next` that holds what batches
  // [first, next) could have: each 100000 samples of mean 0.25.
  Checkpoint plausible(std::uint64_t next, const std::string& shard = "",
                       std::uint64_t first = 0) {
    Checkpoint c;
    c.name = job.name;
    c.config_hash = job.hash();
    c.shard = shard;
    c.next_batch = next;
    Tallies t(1);
    for (std::uint64_t b = first; b < next; ++b) {
      BatchRecord r{{TallyRecord{{100000, 0.25 + 1e-3 * static_cast<double>(b), 400.0}, 0, 0}}};
      t.add(r);
      if (!shard.empty()) c.records.push_back(r);
    }
    c.reduction = t.save();
    return c;
  }
  // Writes `c` with its checksum (the library's own) and expects the run
  // refused for `why`, with the usual fix, and nothing run or written.
  void expect_refused(const Checkpoint& c, const std::string& why,
                      const std::string& extra = "") {
    const fs::path ck = checkpoint_path(out, job.name);
    write_checkpoint(ck, c);
    const auto before = tree(dir);
    Proc r = run_strata("run " + cfg.string() + extra + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("checkpoint " + ck.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("delete it, or run with --restart"), std::string::npos) << r.err;
    EXPECT_EQ(tree(dir), before) << "a refused checkpoint ran";
  }
  fs::path cfg;
  Job job;
};

TEST_F(CheckpointIntegrity, APlausibleCheckpointIsResumed) {
  write_checkpoint(checkpoint_path(out, job.name), plausible(4));
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("resuming from its checkpoint at batch 4 of 10"), std::string::npos)
      << r.out;
  EXPECT_EQ(read_json(out / "small.json")["resumes"], 1);
}

TEST_F(CheckpointIntegrity, ImpossibleContentIsRefusedThoughItsChecksumHolds) {
  expect_refused(plausible(11), "it stands at batch 11, outside batches [0, 10) that the job has");

  Checkpoint c = plausible(4);
  ReducerState s = reducer_state_from_json(c.reduction[0]);
  s.samples.n += 1;  // used beyond the samples drawn
  s.batches.n += 1;
  c.reduction[0] = to_json(s);
  expect_refused(c, "its reduction counts 400001 samples used and 0 NaN or Inf, but batches "
                    "[0, 4) drew 400000");

  c = plausible(4);
  s = reducer_state_from_json(c.reduction[0]);
  s.nonfinite = 5;
  c.reduction[0] = to_json(s);
  expect_refused(c, "counts 400000 samples used and 5 NaN or Inf");

  c = plausible(4);
  s = reducer_state_from_json(c.reduction[0]);
  s.samples.mean = NAN;
  c.reduction[0] = to_json(s);
  expect_refused(c, "its reduction has a mean of nan");

  c = plausible(4);
  s = reducer_state_from_json(c.reduction[0]);
  s.count = 5;
  c.reduction[0] = to_json(s);
  expect_refused(c, "its reduction holds 5 batches, but batches [0, 4) are 4");

  // A shard's records must be its reduction's batches, replayed.
  c = plausible(7, "1/2", 5);
  c.records[1].tallies[0].moments.mean += 1e-9;
  expect_refused(c, "its batch records do not add up to its reduction", " --shard 1/2");
  expect_refused(plausible(3, "1/2", 0), "it stands at batch 3, outside batches [5, 10) that "
                                         "shard 1/2 runs",
                 " --shard 1/2");

  // --restart starts afresh whatever the checkpoint holds.
  Proc r = run_strata("run " + cfg.string() + " -q --restart --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_json(out / "small.json")["resumes"], 0);
}

TEST_F(CheckpointIntegrity, ANameMismatchSaysWhichNames) {
  Checkpoint c = plausible(4);
  c.name = "other";
  expect_refused(c, "was written for job 'other', not for job 'small'");
}

// A run killed (SIGKILL) before its first checkpoint save still went on
// from the checkpoint: every resume counts, however the run ended.
TEST_F(CheckpointIntegrity, EveryResumeIsCountedEvenOfRunsKilledBeforeTheirNextSave) {
  const fs::path long_cfg = write("long.toml", test::kLongJob);
  const fs::path ck = checkpoint_path(out, "long");
  auto wait_for_checkpoint = [&](std::uint64_t resumes) {
    for (int i = 0; i < 4000; ++i) {
      try {
        if (fs::exists(ck) && read_checkpoint(ck).resumes == resumes) return true;
      } catch (const std::exception&) {
        // Replaced while read: try again.
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  };
  auto first = test::start_strata(
      "run " + long_cfg.string() + " -q --checkpoint-every 0.01 --out " + out.string(), dir);
  ASSERT_TRUE(wait_for_checkpoint(0)) << "no checkpoint appeared";
  ::kill(first.pid, SIGINT);
  ASSERT_EQ(test::wait_for(first).status, 130);
  constexpr int kKilled = 3;
  for (int i = 1; i <= kKilled; ++i) {
    // No save on a cadence: only the resume itself reaches the checkpoint.
    auto c = test::start_strata(
        "run " + long_cfg.string() + " -q --checkpoint-every 1000 --out " + out.string(), dir);
    const bool counted = wait_for_checkpoint(i);
    ::kill(c.pid, SIGKILL);
    test::wait_for(c);
    ASSERT_TRUE(counted) << "resume " << i << " never reached the checkpoint";
  }
  Proc r = run_strata("run " + long_cfg.string() + " -q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_json(out / "long.json")["resumes"], kKilled + 1);
}

// A sharded sweep over plain (its shared series, and the remainder batches
// of 1000 and 3000, which are not whole batches of 62) and stratified (a
// point of its own at each N).
const char* kSweepJob = R"toml([[job]]
name = "sw"
dims = 1
integrand = "exp(x[0])"
exact = 1.718281828459045
)toml";
const char* kSweepArgs = " --samples 1000,3000,10001 --sampler plain,stratified -q";

// The sweep_hash of a partial sweep's description, as strata computes it,
// for edits that recompute it.
std::string sweep_hash_of(const nlohmann::json& r) {
  Plan p;
  p.base = job_from_resolved(r["job"]);
  p.base.batch_given = r["batch_given"].get<bool>();
  p.ns = r["samples"].get<std::vector<std::uint64_t>>();
  p.batch = r["batch"].get<std::uint64_t>();
  for (const auto& s : r["samplers"]) p.samplers.push_back(*sampler_from_string(s.get<std::string>()));
  return p.hash();
}

// The index in r["parts"] of a sampler's part in a role at N.
std::size_t part_at(const nlohmann::json& r, const std::string& sampler, const std::string& role,
                    std::uint64_t n) {
  for (std::size_t i = 0; i < r["parts"].size(); ++i) {
    const auto& p = r["parts"][i];
    if (p["sampler"] == sampler && p["role"] == role && p["samples"] == n) return i;
  }
  ADD_FAILURE() << "no " << sampler << " " << role << " at " << n;
  return 0;
}

class SweepMergeIntegrity : public Partials {
 protected:
  void SetUp() override {
    Cli::SetUp();
    cfg = write("sw.toml", kSweepJob);
    shard_both("sweep " + cfg.string() + kSweepArgs, "sw.sweep.json");
  }
};

TEST_F(SweepMergeIntegrity, APartialSweepIsSealedAndAnIntactPairMergesAsBefore) {
  ASSERT_TRUE(part0.contains("checksum"));
  EXPECT_EQ(seal_of(part0), Seal::Intact);
  EXPECT_EQ(seal_of(part1), Seal::Intact);
  ASSERT_EQ(run_strata("sweep " + cfg.string() + kSweepArgs + " --out " + (dir / "whole").string())
                .status,
            0);
  // Read and written again with the same content: still intact.
  write_json(dir / "copy" / "sw.sweep.json", part0);
  Proc m = run_strata("merge " + (dir / "copy").string() + " " + (dir / "s1").string() +
                      " -q --out " + (dir / "m").string());
  ASSERT_EQ(m.status, 0) << m.err;
  const auto whole = read_json(dir / "whole" / "sw.sweep.json");
  const auto merged = read_json(dir / "m" / "sw.sweep.json");
  ASSERT_EQ(merged["points"].size(), 6u);
  for (std::size_t i = 0; i < whole["points"].size(); ++i)
    for (const char* k : {"sampler", "samples", "batch", "batches", "estimate", "stderr"})
      EXPECT_EQ(whole["points"][i][k], merged["points"][i][k]) << i << " " << k;
  EXPECT_TRUE(fs::exists(dir / "m" / "sw.sweep.csv"));
  EXPECT_TRUE(fs::exists(dir / "m" / "sw.sweep.svg"));
}

TEST_F(SweepMergeIntegrity, APartialSweepNamedOtherThanItsJobIsRefusedAndWritesNothing) {
  for (const std::string name : {std::string("../../x"), (dir / "abs").string(), std::string(""),
                                 std::string("other")}) {
    SCOPED_TRACE("name " + name);
    // Both shards renamed alike, as they would merge if the name were taken
    // on trust.
    nlohmann::json j = part0, k = part1;
    j["name"] = k["name"] = name;
    expect_refused(j, "is named \"" + name + "\" but holds job 'sw'", true, k);
    expect_refused(j, "edited or damaged (its checksum does not match its content): rerun shard 0/2",
                   false, k);
  }
}

TEST_F(SweepMergeIntegrity, ASweepsJobNamedLikeAPathIsRefusedEvenWithItsHashesRecomputed) {
  nlohmann::json j = part0, k = part1;
  for (nlohmann::json* r : {&j, &k}) {
    (*r)["job"]["name"] = (*r)["name"] = "../../x";
    (*r)["sweep_hash"] = sweep_hash_of(*r);
    for (auto& p : (*r)["parts"]) {
      p["job"]["name"] = "../../x";
      p["config_hash"] = job_from_resolved(p["job"]).hash();
    }
  }
  expect_refused(j, "'../../x' is not a valid job name", true, k);
}

TEST_F(SweepMergeIntegrity, AnEditedOrMisplacedPartIsRefusedWithOrWithoutItsChecksumRecomputed) {
  const std::size_t series = part_at(part0, "plain", "series", 10001);
  const std::size_t tail = part_at(part0, "plain", "tail", 3000);
  const std::size_t point = part_at(part0, "stratified", "point", 1000);
  nlohmann::json j = part0;
  ASSERT_EQ(j["parts"][series]["records"][3][0], 62);
  j["parts"][series]["records"][3][0] = 63;  // one digit of its count
  expect_refused(j, "edited or damaged (its checksum does not match its content): rerun shard 0/2",
                 false);
  expect_refused(j, "the record of batch 3 counts 63 samples used and 0 NaN or Inf, but the batch "
                    "drew 62");

  // The remainder batch of 3000 draws 3000 - 48 * 62 = 24 samples.
  j = part0;
  ASSERT_EQ(j["parts"][tail]["records"][0][0], 24);
  j["parts"][tail]["records"][0][0] = 62;
  expect_refused(j, "the record of batch 48 counts 62 samples used and 0 NaN or Inf, but the batch "
                    "drew 24");

  j = part0;
  j["parts"][point]["records"][5][1] = double_bits(NAN);
  expect_refused(j, "the record of batch 5 has a mean of nan");

  // Batches shard 0 does not run, with a record to match.
  j = part0;
  auto& pt = j["parts"][point];
  pt["shard"]["end_batch"] = 9;
  pt["records"].push_back(pt["records"][7]);
  expect_refused(j, "it covers batches [0, 9), but shard 0/2 of the job runs [0, 8)");

  // The remainder batch of 10001 is shard 1's to run.
  j = part0;
  nlohmann::json moved = part1["parts"][part_at(part1, "plain", "tail", 10001)];
  moved["shard"]["index"] = 0;
  moved["config_hash"] = job_from_resolved(moved["job"]).hash();
  j["parts"].push_back(moved);
  expect_refused(j, "its plain tail at N = 10001 is not shard 0/2's to run");

  // The point of 1000 holding the job of the point of 3000, hash and all.
  j = part0;
  j["parts"][point]["job"] = part0["parts"][part_at(part0, "stratified", "point", 3000)]["job"];
  j["parts"][point]["config_hash"] = job_from_resolved(j["parts"][point]["job"]).hash();
  expect_refused(j, "its stratified point at N = 1000 holds a job other than the sweep's");

  // A part of shard 1 in shard 0's file.
  j = part0;
  j["parts"][point] = part1["parts"][part_at(part1, "stratified", "point", 1000)];
  expect_refused(j, "its stratified point at N = 1000 is of shard 1/2, not of the file's 0/2");

  j = part0;
  j["parts"][point]["role"] = "series";
  expect_refused(j, "its stratified series at N = 1000 is no part of the sweep");

  j = part0;
  j.erase("checksum");
  expect_refused(j, "it carries no checksum", false);
}

// A sweep that cannot be joined (a shard missing) writes nothing, for it or
// for the run merged beside it, as a refused run does.
TEST_F(SweepMergeIntegrity, ASweepThatCannotBeJoinedWritesNothingForAnyJob) {
  const fs::path run_cfg = write("jobs.toml", kJob);
  for (int i = 0; i < 2; ++i)
    ASSERT_EQ(run_strata("run " + run_cfg.string() + " -q --shard " + std::to_string(i) +
                         "/2 --out " + (dir / ("r" + std::to_string(i))).string())
                  .status,
              0);
  const auto before = tree(dir);
  Proc m = run_strata("merge " + (dir / "r0").string() + " " + (dir / "r1").string() + " " +
                      (dir / "s0").string() + " --out " + (dir / "m").string());
  EXPECT_EQ(m.status, 2) << m.err;
  EXPECT_NE(m.err.find("sweep of job 'sw': missing shard 1 of 2"), std::string::npos) << m.err;
  EXPECT_NE(m.err.find("nothing was merged"), std::string::npos) << m.err;
  EXPECT_EQ(tree(dir), before) << "a refused merge wrote something";
}

// configs/cornell.toml at 8 x 8 pixels, 4 samples per pixel in passes of 2.
std::string tiny_cornell() {
  std::string t = test::read_text(fs::path(STRATA_SOURCE_DIR) / "configs" / "cornell.toml");
  t = std::regex_replace(t, std::regex("width = 256"), "width = 8");
  t = std::regex_replace(t, std::regex("height = 256"), "height = 8");
  return std::regex_replace(t, std::regex("spp = 256"), "spp = 4\nspp_per_pass = 2");
}

// A render's partial holds its rows' saved pixels, not records: their
// counts and moments are checked (every pixel of a finished shard has drawn
// all its samples), and so are a render checkpoint's.
TEST_F(MergeIntegrity, ARendersPixelsAreCheckedInPartialsAndCheckpoints) {
  const fs::path render = write("cornell.toml", tiny_cornell());
  for (int i = 0; i < 2; ++i)
    ASSERT_EQ(run_strata("run " + render.string() + " -q --shard " + std::to_string(i) +
                         "/2 --out " + (dir / ("r" + std::to_string(i))).string())
                  .status,
              0);
  const auto r0 = read_json(dir / "r0" / "cornell.json");
  const auto r1 = read_json(dir / "r1" / "cornell.json");
  const std::string state = r0["reduction"]["state"];
  auto with_word = [&](std::uint64_t pixel, int word, double v) {
    nlohmann::json j = r0;
    std::string s = state;
    s.replace((pixel * STRATA_PIXEL_WORDS + word) * 16, 16, double_bits(v));
    j["reduction"]["state"] = s;
    return j;
  };
  auto word = [&](std::uint64_t pixel, int w) {
    return double_from_bits(state.substr((pixel * STRATA_PIXEL_WORDS + w) * 16, 16));
  };
  auto refused = [&](const nlohmann::json& edited, const std::string& why) {
    nlohmann::json j = edited;
    seal_json(j);
    write_json(dir / "bad" / "cornell.json", j);
    const auto before = tree(dir);
    Proc m = run_strata("merge " + (dir / "bad").string() + " " + (dir / "r1").string() +
                        " --out " + (dir / "m").string());
    EXPECT_EQ(m.status, 2) << m.err;
    EXPECT_NE(m.err.find(why), std::string::npos) << m.err;
    EXPECT_EQ(tree(dir), before) << "a refused merge wrote something";
  };
  ASSERT_EQ(word(3, STRATA_PIXEL_N) + word(3, STRATA_PIXEL_NONFINITE), 4.0);
  refused(with_word(3, STRATA_PIXEL_N, word(3, STRATA_PIXEL_N) + 1),
          "pixel 3 holds 5 samples, but 2 passes drew 4");
  refused(with_word(5, STRATA_PIXEL_MEAN + 1, NAN), "pixel 5 has a mean of nan");
  refused(with_word(6, STRATA_PIXEL_M2, -2.0), "pixel 6 has a sum of squared deviations of -2");
  // Shard 1's rows in shard 0's file.
  nlohmann::json moved = r0;
  moved["reduction"] = r1["reduction"];
  refused(moved, "its reduction is not this render's");
  // Intact, the shards merge.
  Proc m = run_strata("merge " + (dir / "r0").string() + " " + (dir / "r1").string() +
                      " -q --out " + (dir / "m").string());
  EXPECT_EQ(m.status, 0) << m.err;

  // A checkpoint of shard 0 after its first pass of 2: its pixels hold 2
  // samples each, not 3.
  const Job job = load_configs({render.string()}, {}).at(0);
  Checkpoint c;
  c.name = job.name;
  c.config_hash = job.hash();
  c.shard = "0/2";
  c.next_batch = 1;
  nlohmann::json saved = r0["reduction"];
  saved["passes"] = 1;
  std::string half = state;
  for (std::uint64_t p = 0; p < 32; ++p) {
    half.replace((p * STRATA_PIXEL_WORDS + STRATA_PIXEL_N) * 16, 16, double_bits(2));
    half.replace((p * STRATA_PIXEL_WORDS + STRATA_PIXEL_NONFINITE) * 16, 16, double_bits(0));
  }
  half.replace((7 * STRATA_PIXEL_WORDS + STRATA_PIXEL_N) * 16, 16, double_bits(3));
  saved["state"] = half;
  c.reduction = saved;
  const fs::path ck = checkpoint_path(dir / "rc", job.name);
  write_checkpoint(ck, c);
  Proc r = run_strata("run " + render.string() + " --shard 0/2 --out " + (dir / "rc").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("pixel 7 holds 3 samples, but 1 pass drew 2"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "rc" / "cornell.json"));
}

}  // namespace
}  // namespace strata
