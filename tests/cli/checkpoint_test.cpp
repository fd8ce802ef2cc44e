// Checkpoints and resume through `strata run`: a run stopped by SIGINT or
// SIGTERM, or killed by SIGKILL, resumes to exactly the bits of one that was
// never interrupted; a checkpoint of another config, or a damaged one, is
// refused.
#include "core/checkpoint.hpp"

#include <gtest/gtest.h>
#include <signal.h>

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

}  // namespace
