// The batch loop against a kind made up for the test (no device): the
// contract any kind relies on. A range split anywhere, resumed from a
// checkpoint or continued from a reduction ends on the bits of one run;
// the loop stops at the batch that meets a target, after the launch a stop
// is asked in, and checkpoints only kinds that resume.
#include "run/batch_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <optional>

#include "core/exact_json.hpp"
#include "core/launch_pacer.hpp"
#include "core/tallies.hpp"

namespace strata {
namespace {

// Batch b of `Counting` adds the values 1/(b + k + 1), k < 100, to one tally,
// in launches of three batches.
class Counting : public PreparedJob {
 public:
  // With `target`, the job has a target error, met once that many batches
  // have merged.
  explicit Counting(std::uint64_t batches, bool resumable = true,
                    std::optional<std::uint64_t> target = std::nullopt)
      : target(target), batches_(batches), resumable_(resumable) {
    job_.name = "counting";
    job_.samples = batches * 100;
    job_.batch = 100;
    job_.sampler = Sampler::Plain;
    if (target) job_.target_rel = 1;
  }
  const Job& job() const override { return job_; }
  std::uint64_t batches() const override { return batches_; }
  Capabilities can() const override { return {true, resumable_, true}; }
  std::string describe() const override { return "counting"; }
  const BuildInfo& build() const override { return info_; }
  void warm_up() override {}
  std::unique_ptr<PreparedJob> rebind(const Job&) const override {
    return std::make_unique<Counting>(*this);
  }
  std::string refusal(const Job&) const override { return ""; }
  std::unique_ptr<Reduction> start() const override { return std::make_unique<Tallies>(1); }
  std::unique_ptr<Reduction> restore(const nlohmann::json& saved) const override {
    return std::make_unique<Tallies>(Tallies::restore(saved, 1));
  }
  std::uint64_t run(std::uint64_t first, std::uint64_t end, Reduction& r,
                    const BatchHooks& hooks) override {
    end = std::min(end, batches_);
    for (std::uint64_t b = first; b < end;) {
      const std::uint64_t launch_end = std::min(end, b + 3);
      for (; b < launch_end; ++b) {
        BatchRecord rec{{TallyRecord{}}};
        for (int k = 0; k < 100; ++k)
          rec.tallies[0].moments.add(1.0 / static_cast<double>(b + k + 1));
        r.add(rec);
        ++runs;
        if (hooks.batch && hooks.batch(b, rec, r)) return b + 1;
      }
      if (hooks.launch && !hooks.launch(work(first, b), work(first, end))) return b;
    }
    return end;
  }
  std::uint64_t work(std::uint64_t first, std::uint64_t end) const override {
    return end > first ? (end - first) * 100 : 0;
  }
  bool target_met(const Reduction& r) const override { return target && r.merged() >= *target; }
  Result result(const Reduction& r) const override {
    Result res;
    res.job = job_;
    res.estimate = dynamic_cast<const Tallies&>(r)[0].finish(Sampler::Plain, 1);
    res.next_batch = r.merged();
    return res;
  }

  std::optional<std::uint64_t> target;
  int runs = 0;  // batches computed

 private:
  Job job_;
  std::uint64_t batches_;
  bool resumable_;
  BuildInfo info_;
};

std::string bits(const Result& r) {
  return double_bits(r.estimate.estimate) + " " + double_bits(r.estimate.standard_error) + " " +
         std::to_string(r.estimate.used);
}

TEST(BatchLoop, RangesSplitAnywhereGiveTheBitsOfOneRun) {
  Counting job(20);
  const std::string whole = bits(run_batches(job, {}).result);
  for (std::uint64_t cut : {0u, 1u, 7u, 19u, 20u}) {
    LoopOptions a;
    a.end = cut;
    LoopOutcome first = run_batches(job, a);
    EXPECT_TRUE(first.result.complete);
    LoopOptions b;
    b.first = cut;
    const LoopOutcome rest = run_batches(job, b, first.reduction.get());
    EXPECT_EQ(bits(rest.result), whole) << "cut at " << cut;
    EXPECT_EQ(rest.result.next_batch, 20u);
  }
}

TEST(BatchLoop, AStoppedRunCheckpointsAndResumesToTheSameBits) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "strata_batch_loop";
  std::filesystem::create_directories(dir);
  Counting job(20);
  const std::string whole = bits(run_batches(job, {}).result);
  LoopOptions o;
  o.checkpoint = dir / "counting.checkpoint.json";
  int launches = 0;
  o.stop = [&] { return ++launches == 2; };  // after the second launch: 6 batches
  const LoopOutcome stopped = run_batches(job, o);
  EXPECT_FALSE(stopped.result.complete);
  EXPECT_TRUE(stopped.checkpointed);
  EXPECT_EQ(stopped.result.next_batch, 6u);
  const Checkpoint ck = read_checkpoint(o.checkpoint);
  EXPECT_EQ(ck.next_batch, 6u);
  LoopOptions again;
  again.resume = ck;
  const LoopOutcome resumed = run_batches(job, again);
  EXPECT_TRUE(resumed.result.complete);
  EXPECT_EQ(resumed.result.resumes, 1u);
  EXPECT_EQ(bits(resumed.result), whole);

  Counting whole_only(20, /*resumable=*/false);
  std::filesystem::remove(o.checkpoint);
  launches = 0;
  EXPECT_FALSE(run_batches(whole_only, o).checkpointed);
  EXPECT_FALSE(std::filesystem::exists(o.checkpoint)) << "a kind that does not resume was saved";
}

// A resumed run that never gets to its next save (killed, or failed) still
// went on from the checkpoint: the resume is on disk before its first batch.
TEST(BatchLoop, AResumeIsSavedBeforeTheFirstBatchSoEveryResumeCounts) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "strata_batch_loop_resumes";
  std::filesystem::create_directories(dir);
  Counting job(20);
  LoopOptions o;
  o.checkpoint = dir / "counting.checkpoint.json";
  int launches = 0;
  o.stop = [&] { return ++launches == 1; };
  ASSERT_TRUE(run_batches(job, o).checkpointed);
  constexpr std::uint64_t kFailed = 4;
  for (std::uint64_t i = 1; i <= kFailed; ++i) {
    LoopOptions again = o;
    again.resume = read_checkpoint(o.checkpoint);
    again.checkpoint_interval = 1e9;  // no save on a cadence
    again.stop = [] () -> bool { throw std::runtime_error("the device went away"); };
    EXPECT_THROW(run_batches(job, again), std::runtime_error);
    EXPECT_EQ(read_checkpoint(o.checkpoint).resumes, i);
  }
  LoopOptions last;
  last.resume = read_checkpoint(o.checkpoint);
  EXPECT_EQ(run_batches(job, last).result.resumes, kFailed + 1);
}

TEST(BatchLoop, StopsAtTheBatchThatMeetsTheTargetWhateverTheLaunches) {
  Counting t(20, true, 8);
  const LoopOutcome o = run_batches(t, {});
  EXPECT_TRUE(o.result.complete);
  EXPECT_EQ(o.result.next_batch, 8u);
  EXPECT_EQ(t.runs, 8) << "batches after the target were computed";
  // Continued from batch 5, it stops at the same batch.
  LoopOptions head;
  head.end = 5;
  LoopOutcome a = run_batches(t, head);
  LoopOptions tail;
  tail.first = 5;
  EXPECT_EQ(run_batches(t, tail, a.reduction.get()).result.next_batch, 8u);
}

TEST(BatchLoop, KeepsTheRecordsOfItsRange) {
  Counting job(10);
  LoopOptions o;
  o.first = 3;
  o.end = 7;
  o.keep_records = true;
  std::uint64_t last_done = 0, last_total = 0;
  o.progress = [&](std::uint64_t d, std::uint64_t t) {
    last_done = d;
    last_total = t;
  };
  const LoopOutcome r = run_batches(job, o);
  ASSERT_EQ(r.records.size(), 4u);
  EXPECT_EQ(r.first, 3u);
  EXPECT_EQ(r.end, 7u);
  EXPECT_EQ(last_done, 400u);
  EXPECT_EQ(last_total, 400u);
  // Replayed in order, they are the range's reduction.
  Tallies replay(1);
  for (const auto& rec : r.records) replay.add(rec);
  EXPECT_EQ(replay.save(), r.reduction->save());
}

// The size of the next launch from the seconds the last took: toward the
// target, at most kLaunchGrowth times bigger at a step, within [least, cap].
TEST(LaunchPacer, SizesLaunchesInSecondsWithinTheirBounds) {
  // A launch of 100 units in 0.1 s: 250 would take the target 0.25 s.
  EXPECT_EQ(next_launch_size(100, 100, 0.1, 1, 1u << 20), 250u);
  // Far too fast: grows by kLaunchGrowth at most, and to the cap at most.
  EXPECT_EQ(next_launch_size(100, 100, 1e-6, 1, 1u << 20), 400u);
  EXPECT_EQ(next_launch_size(100, 100, 1e-6, 1, 300), 300u);
  EXPECT_EQ(next_launch_size(100, 100, 0, 1, 1u << 20), 400u);
  // Too slow: shrinks at once, but not below least.
  EXPECT_EQ(next_launch_size(100, 100, 2.5, 1, 1u << 20), 10u);
  EXPECT_EQ(next_launch_size(100, 100, 2.5, 16, 1u << 20), 16u);
  EXPECT_EQ(next_launch_size(100, 100, 1e9, 1, 1u << 20), 1u);
  // A piece far smaller than the size (the end of a range) says nothing of
  // the rate.
  EXPECT_EQ(next_launch_size(100, 3, 1.0, 1, 1u << 20), 100u);

  LaunchPacer p(2, 2, 1000);
  EXPECT_EQ(p.size(), 2u);
  // A device that does 4000 units/s: from 2 to 8, 32, 128, then 1000 (the
  // target's) and it stays there.
  std::vector<std::uint64_t> sizes;
  for (int i = 0; i < 6; ++i) {
    p.measured(p.size(), static_cast<double>(p.size()) / 4000);
    sizes.push_back(p.size());
  }
  EXPECT_EQ(sizes, (std::vector<std::uint64_t>{8, 32, 128, 512, 1000, 1000}));
  // Then 10 units/s (a slow stretch of the integrand): back to the least at once.
  p.measured(1000, 100);
  EXPECT_EQ(p.size(), 2u);
}

}  // namespace
}  // namespace strata
