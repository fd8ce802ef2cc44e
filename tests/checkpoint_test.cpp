// Checkpoints and resume: a run split anywhere, stopped by SIGINT or killed
// by SIGKILL, ends on exactly the bits of one that was never interrupted; a
// checkpoint of another config, or a damaged one, is refused.
#include "core/checkpoint.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "cli_support.hpp"
#include "core/exact_json.hpp"
#include "test_support.hpp"

namespace {

using namespace strata;
using strata::test::Cli;
using strata::test::numbers_of;
using strata::test::Proc;
using strata::test::read_json;
using strata::test::read_text;

void expect_same_bits(const Estimate& a, const Estimate& b) {
  EXPECT_EQ(double_bits(a.estimate), double_bits(b.estimate));
  EXPECT_EQ(double_bits(a.standard_error), double_bits(b.standard_error));
  EXPECT_EQ(double_bits(a.variance), double_bits(b.variance));
  EXPECT_EQ(a.used, b.used);
  EXPECT_EQ(a.batches, b.batches);
}

class Resume : public ::testing::TestWithParam<const char*> {};

// Batch ranges run one after another from the reducer so far give the bits
// of one whole run: the property checkpoints, shards and sweeps rest on.
TEST_P(Resume, SplitRangesGiveTheBitsOfOneRun) {
  Job job = test::job_from_toml(std::string("[[job]]\nname = \"split\"\ndims = 3\n") +
                                "integrand = \"x[0] * exp(x[1]) + x[2]\"\nsamples = 1003001\n"
                                "batch = 20000\nsampler = \"" +
                                GetParam() + "\"\n");
  IntegrateBuild pj = prepare(test::device(), test::cache(), job);
  const IntegrateOutcome whole = run_integrate(test::device(), pj, {});
  ASSERT_TRUE(whole.complete);
  Reducer r;
  // The last cut repeats: an empty range at the end (a checkpoint saved after
  // the last batch) must merge nothing, a short last batch included.
  for (std::uint64_t cut : {std::uint64_t{0}, std::uint64_t{7}, std::uint64_t{8}, std::uint64_t{31},
                            job.batches() - 1, job.batches(), job.batches()}) {
    RunOptions o;
    o.first_batch = r.state().count;
    o.end_batch = cut;
    r = run_integrate(test::device(), pj, o, r).reducer;
    EXPECT_EQ(r.state().count, cut);
  }
  expect_same_bits(r.finish(job.sampler, job.estimate_scale()), whole.estimate);
}

// Stopping from after_launch leaves a reducer and a position that resume
// (152 or 153 batches of 2^20, in launches of 32).
TEST_P(Resume, StoppingAfterALaunchResumes) {
  Job job = test::job_from_toml(std::string("[[job]]\nname = \"stop\"\ndims = 2\n") +
                                "integrand = \"x[0] * x[1]\"\nsamples = 1.6e8\n"
                                "sampler = \"" +
                                GetParam() + "\"\n");
  IntegrateBuild pj = prepare(test::device(), test::cache(), job);
  const IntegrateOutcome whole = run_integrate(test::device(), pj, {});
  int launches = 0;
  RunOptions stop;
  stop.after_launch = [&](std::uint64_t, const Reducer&) { return ++launches < 3; };
  const IntegrateOutcome part = run_integrate(test::device(), pj, stop);
  ASSERT_FALSE(part.complete);
  EXPECT_GT(part.next_batch, 0u);
  EXPECT_LT(part.next_batch, job.batches());
  EXPECT_EQ(part.reducer.state().count, part.next_batch);
  RunOptions rest;
  rest.first_batch = part.next_batch;
  const IntegrateOutcome done = run_integrate(test::device(), pj, rest, part.reducer);
  ASSERT_TRUE(done.complete);
  expect_same_bits(done.estimate, whole.estimate);
}

INSTANTIATE_TEST_SUITE_P(Samplers, Resume,
                         ::testing::Values("plain", "stratified", "latin", "sobol"));

TEST(CheckpointFile, RoundTripsBitsAndRefusesDamage) {
  const auto path = std::filesystem::path(::testing::TempDir()) / "strata_ck" / "x.checkpoint.json";
  Checkpoint c;
  c.name = "x";
  c.config_hash = "0123456789abcdef";
  c.shard = "1/3";
  c.next_batch = 42;
  ReducerState state;
  state.samples = {1e6, 0.1 + 0.2, 1.0 / 3.0};
  state.batches = {1e6, -0.0, 5e-324};
  state.nonfinite = 7;
  state.count = 42;
  state.nonempty = 41;
  c.reduction = nlohmann::json::array({to_json(state)});
  c.records = {BatchRecord{{{{1000, 0.5, 2.5}, 1}}}, BatchRecord{{{{999, 1e-300, 0}, 0}}}};
  c.seconds = 1.25;
  c.resumes = 2;
  write_checkpoint(path, c);
  const Checkpoint r = read_checkpoint(path);
  EXPECT_EQ(r.name, c.name);
  EXPECT_EQ(r.config_hash, c.config_hash);
  EXPECT_EQ(r.shard, c.shard);
  EXPECT_EQ(r.next_batch, 42u);
  EXPECT_EQ(r.reduction, c.reduction);
  EXPECT_EQ(to_json(reducer_state_from_json(r.reduction[0])), to_json(state));
  EXPECT_EQ(records_json(r.records), records_json(c.records));
  EXPECT_EQ(r.seconds, 1.25);
  EXPECT_EQ(r.resumes, 2u);

  std::string text = read_text(path);
  const auto at = text.find("\"next_batch\": 42");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 16, "\"next_batch\": 43");
  std::ofstream(path) << text;
  EXPECT_THROW(
      {
        try {
          read_checkpoint(path);
        } catch (const std::exception& e) {
          EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
  std::ofstream(path) << "{ not json";
  EXPECT_THROW(read_checkpoint(path), std::runtime_error);
}

// About a second of sampling, in 9 launches of 2^25 samples (5 for a shard
// of two): long enough to be stopped in the middle.
const char* kLong = R"toml([[job]]
name = "long"
dims = 3
integrand = "x[0] * x[1] + sin(x[2])"
samples = 3e8
sampler = "stratified"
precision = "single"
)toml";

class Interrupt : public Cli {
 protected:
  // Starts a run and waits for its first checkpoint.
  strata::test::Child start_and_wait(const std::string& extra = "") {
    cfg = write("long.toml", kLong);
    auto c = strata::test::start_strata(
        "run " + cfg.string() + " --checkpoint-every 0.01 --out " + out.string() + extra, dir);
    const auto ck = checkpoint_path(out, "long");
    for (int i = 0; i < 3000 && !std::filesystem::exists(ck); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_TRUE(std::filesystem::exists(ck)) << "no checkpoint appeared";
    return c;
  }
  nlohmann::json reference() {
    Proc r =
        strata::test::run_strata("run " + cfg.string() + " -q --out " + (dir / "ref").string());
    EXPECT_EQ(r.status, 0) << r.err;
    return numbers_of(read_json(dir / "ref" / "long.json"));
  }
  std::filesystem::path cfg;
};

TEST_F(Interrupt, SigintSavesACheckpointAndExits130ThenResumesToTheSameBits) {
  auto c = start_and_wait();
  ::kill(c.pid, SIGINT);
  Proc p = strata::test::wait_for(c);
  EXPECT_EQ(p.status, 130) << p.err;
  EXPECT_NE(p.err.find("interrupted at batch"), std::string::npos) << p.err;
  EXPECT_TRUE(std::filesystem::exists(checkpoint_path(out, "long")));
  EXPECT_FALSE(std::filesystem::exists(out / "long.json"));
  const auto at = read_json(checkpoint_path(out, "long"))["checkpoint"]["next_batch"];
  EXPECT_GT(at.get<int>(), 0);

  Proc r = strata::test::run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("resuming from its checkpoint"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(checkpoint_path(out, "long"))) << "checkpoint left behind";
  const auto result = read_json(out / "long.json");
  EXPECT_EQ(result["resumes"], 1);
  EXPECT_EQ(numbers_of(result), reference());
}

TEST_F(Interrupt, SigkillLosesOnlyTheWorkSinceTheLastCheckpoint) {
  auto c = start_and_wait();
  ::kill(c.pid, SIGKILL);
  Proc p = strata::test::wait_for(c);
  EXPECT_EQ(p.status, 128 + SIGKILL);
  // The checkpoint holds the work done before the kill: the rerun starts there.
  const Checkpoint ck = read_checkpoint(checkpoint_path(out, "long"));
  EXPECT_GT(ck.next_batch, 0u);
  EXPECT_EQ(ck.reduction[0]["count"].get<std::uint64_t>(), ck.next_batch);
  Proc r = strata::test::run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("resuming"), std::string::npos) << r.out;
  EXPECT_EQ(numbers_of(read_json(out / "long.json")), reference());
}

// A shard stopped by SIGTERM (as Slurm sends before a time limit) resumes,
// and merges with the other shard into the unsharded bits.
TEST_F(Interrupt, AShardStoppedBySigtermResumesAndMerges) {
  auto c = start_and_wait(" --shard 1/2");
  ::kill(c.pid, SIGTERM);
  Proc p = strata::test::wait_for(c);
  EXPECT_EQ(p.status, 128 + SIGTERM) << p.err;
  ASSERT_EQ(read_checkpoint(checkpoint_path(out, "long")).shard, "1/2");
  Proc other =
      strata::test::run_strata("run " + cfg.string() + " --shard 0/2 --out " + out.string());
  EXPECT_EQ(other.status, 2) << "a checkpoint of shard 1 must not serve shard 0";
  EXPECT_NE(other.err.find("belongs to shard 1/2"), std::string::npos) << other.err;
  Proc r =
      strata::test::run_strata("run " + cfg.string() + " --shard 1/2 -q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  Proc s = strata::test::run_strata("run " + cfg.string() + " --shard 0/2 -q --out " +
                                    (dir / "s0").string());
  ASSERT_EQ(s.status, 0) << s.err;
  Proc m = strata::test::run_strata("merge " + out.string() + " " + (dir / "s0").string() +
                                    " --out " + (dir / "merged").string());
  ASSERT_EQ(m.status, 0) << m.err;
  const auto merged = read_json(dir / "merged" / "long.json");
  EXPECT_EQ(merged["resumes"], 1);
  EXPECT_EQ(numbers_of(merged), reference());
}

TEST_F(Interrupt, ACheckpointOfAnotherConfigIsRefusedUnlessRestart) {
  auto c = start_and_wait();
  ::kill(c.pid, SIGINT);
  ASSERT_EQ(strata::test::wait_for(c).status, 130);
  Proc r = strata::test::run_strata("run " + cfg.string() + " --seed 9 --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("was written for config hash"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--restart"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out / "long.json")) << "a refused run ran";

  Proc s = strata::test::run_strata("run " + cfg.string() + " --seed 9 --restart -q --out " +
                                    out.string());
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_EQ(read_json(out / "long.json")["seed"], 9);
  EXPECT_EQ(read_json(out / "long.json")["resumes"], 0);
}

TEST_F(Interrupt, ADamagedCheckpointIsRefused) {
  auto c = start_and_wait();
  ::kill(c.pid, SIGINT);
  ASSERT_EQ(strata::test::wait_for(c).status, 130);
  const auto ck = checkpoint_path(out, "long");
  std::string text = read_text(ck);
  const auto at = text.find("\"count\": ");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 9, "1");
  std::ofstream(ck) << text;
  Proc r = strata::test::run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("checksum"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out / "long.json"));
}

}  // namespace
