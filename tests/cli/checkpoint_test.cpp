// Checkpoints and resume through `strata run`: a run stopped by SIGINT or
// SIGTERM, or killed by SIGKILL, resumes to exactly the bits of one that was
// never interrupted; a checkpoint of another config, or a damaged one, is
// refused.
#include "core/checkpoint.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "cli_support.hpp"

namespace {

using namespace strata;
using strata::test::Cli;
using strata::test::numbers_of;
using strata::test::Proc;
using strata::test::read_json;
using strata::test::read_text;

class Interrupt : public Cli {
 protected:
  // Starts a run and waits for its first checkpoint.
  strata::test::Child start_and_wait(const std::string& extra = "") {
    cfg = write("long.toml", strata::test::kLongJob);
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

// A slow integrand: a hundred thousand steps of a recurrence per sample, so
// that its 16 batches of 62500 samples take seconds even on a fast idle
// machine (two checkpoints must come before the end), and the whole job
// would fit in one launch of the 2^25-sample cap.
constexpr const char* kSlowJob = R"toml([[job]]
name = "slow"
dims = 2
integrand = """
  real t = x[0];
  for (int i = 0; i < 100000; ++i) t = t * 0.999 + 0.001 * x[1];
  return t;
"""
samples = 1_000_000
sampler = "stratified"
)toml";

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Launches are sized in seconds, so a job of one launch's worth of a slow
// integrand checkpoints on its cadence and stops at once when asked, and
// still resumes to the bits of a run never interrupted. (Margins are wide:
// the machine running the tests may be loaded.)
TEST_F(Interrupt, ASlowIntegrandCheckpointsOnItsCadenceAndStopsWithinASecond) {
  const auto cfg = write("slow.toml", kSlowJob);
  const auto ck = checkpoint_path(out, "slow");
  const auto t0 = std::chrono::steady_clock::now();
  auto c = strata::test::start_strata(
      "run " + cfg.string() + " --checkpoint-every 1 -q --out " + out.string(), dir);
  // The first checkpoint comes a second after sampling starts, which is after
  // the kernel's build (seconds where the program cache is cold); the cadence
  // is the time from it to the next one.
  while (!std::filesystem::exists(ck) && seconds_since(t0) < 60)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!std::filesystem::exists(ck)) {
    ::kill(c.pid, SIGKILL);
    strata::test::wait_for(c);
    FAIL() << "no checkpoint in 60 s of a run with --checkpoint-every 1";
  }
  auto batch_saved = [&]() -> std::uint64_t {
    try {
      return read_checkpoint(ck).next_batch;
    } catch (const std::exception&) {
      return 0;  // being replaced, or gone at the end
    }
  };
  const std::uint64_t first = batch_saved();
  const auto t_first = std::chrono::steady_clock::now();
  while (batch_saved() <= first && seconds_since(t_first) < 5)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const double appeared = seconds_since(t_first);
  if (batch_saved() <= first) {
    ::kill(c.pid, SIGKILL);
    strata::test::wait_for(c);
    FAIL() << "no second checkpoint within 5 s of the first with --checkpoint-every 1";
  }
  EXPECT_FALSE(std::filesystem::exists(out / "slow.json")) << "finished before it could be stopped";
  const auto t1 = std::chrono::steady_clock::now();
  ::kill(c.pid, SIGINT);
  Proc p = strata::test::wait_for(c);
  const double stopping = seconds_since(t1);
  EXPECT_EQ(p.status, 130) << p.err;
  EXPECT_LT(stopping, 1.5) << "SIGINT took " << stopping << " s to stop the run (checkpoint at "
                           << appeared << " s)";
  const Checkpoint saved = read_checkpoint(ck);
  EXPECT_GT(saved.next_batch, 0u);
  EXPECT_LT(saved.next_batch, 16u);

  Proc r = strata::test::run_strata("run " + cfg.string() + " -q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_json(out / "slow.json")["resumes"], 1);
  Proc whole =
      strata::test::run_strata("run " + cfg.string() + " -q --out " + (dir / "ref").string());
  ASSERT_EQ(whole.status, 0) << whole.err;
  EXPECT_EQ(numbers_of(read_json(out / "slow.json")),
            numbers_of(read_json(dir / "ref" / "slow.json")));
}

// Launches are made as they are needed, so memory does not grow with the
// samples: a job of 2^62 samples that meets its target in a few batches
// finishes, and small.
TEST_F(Cli, AJobOfTwoToTheSixtyTwoSamplesStopsAtItsTargetInLittleMemory) {
  const auto cfg = write("huge.toml", R"toml([[job]]
name = "huge"
dims = 2
integrand = "x[0] + x[1]"
samples = 4_611_686_018_427_387_904
target_rel_error = 1e-3
)toml");
  auto c = strata::test::start_strata("run " + cfg.string() + " -q --out " + out.string(), dir);
  int rc = 0;
  struct rusage usage {};
  ASSERT_EQ(::wait4(c.pid, &rc, 0, &usage), c.pid);
  ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << read_text(c.err);
  const auto result = read_json(out / "huge.json");
  EXPECT_EQ(result["converged"], true);
  EXPECT_LT(result["batches"].get<std::uint64_t>(), 1000u);
  // ru_maxrss is in KiB: a run of any size holds the device's runtime, the
  // compiler and two launches' buffers, a few hundred MiB.
  EXPECT_LT(usage.ru_maxrss, 1024 * 1024) << "peak resident KiB";
}

}  // namespace
