// What a checkpoint or a partial may hold, against its job (run/integrity),
// and the checksum both are sealed with (core/hash): content that could not
// have come from the job's batches is refused, whatever its checksum says.
#include "run/integrity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/exact_json.hpp"
#include "core/hash.hpp"
#include "core/tallies.hpp"
#include "integrate/grid_job.hpp"

namespace strata {
namespace {

// 1050 samples in batches of 100: ten whole ones and a last of 50.
Job plain_job() {
  Job j;
  j.name = "x";
  j.samples = 1050;
  j.batch = 100;
  j.sampler = Sampler::Plain;
  return j;
}

std::vector<BatchRecord> drawn(const Job& job, std::uint64_t first, std::uint64_t end) {
  std::vector<BatchRecord> rs;
  for (std::uint64_t b = first; b < end; ++b) {
    const auto n = static_cast<double>(samples_before(job, b + 1) - samples_before(job, b));
    rs.push_back(BatchRecord{{TallyRecord{{n - 1, 0.5, 2.0}, 1, 0}}});
  }
  return rs;
}

TEST(Integrity, SamplesBeforeABatchIncludeAShortLastOne) {
  const Job j = plain_job();
  EXPECT_EQ(j.batches(), 11u);
  EXPECT_EQ(samples_before(j, 0), 0u);
  EXPECT_EQ(samples_before(j, 10), 1000u);
  EXPECT_EQ(samples_before(j, 11), 1050u);
  EXPECT_EQ(samples_before(j, 99), 1050u);
}

TEST(Integrity, RecordsMustCountTheirBatchesSamplesWithFiniteMoments) {
  const Job j = plain_job();
  EXPECT_EQ(records_problem(j, 8, drawn(j, 8, 11)), "");
  auto rs = drawn(j, 8, 11);
  rs[2].tallies[0].nonfinite = 2;  // the short last batch: 50 samples
  EXPECT_EQ(records_problem(j, 8, rs),
            "the record of batch 10 counts 49 samples used and 2 NaN or Inf, but the batch "
            "drew 50");
  rs = drawn(j, 8, 11);
  rs[0].tallies[0].moments.m2 = NAN;
  EXPECT_EQ(records_problem(j, 8, rs), "the record of batch 8 has a sum of squared deviations of nan");
  rs = drawn(j, 8, 11);
  rs[1].tallies[0].attempts = 500;
  EXPECT_NE(records_problem(j, 8, rs).find("but the job does not reject"), std::string::npos);
  EXPECT_NE(records_problem(j, 9, drawn(j, 8, 11)).find("up to batch 12 of a job of 11"),
            std::string::npos);

  Job r = plain_job();
  r.integral().importance.method = Importance::Method::Rejection;
  rs = drawn(r, 0, 2);
  rs[0].tallies[0].attempts = 250;
  rs[1].tallies[0].attempts = 99;  // fewer candidates than the 100 samples kept
  EXPECT_EQ(records_problem(r, 0, rs),
            "the record of batch 1 counts 99 candidates for 100 samples kept");
}

Checkpoint shard_checkpoint(const Job& j, std::uint64_t next) {
  // Shard 1/2 of 11 batches runs [5, 11).
  Checkpoint c;
  c.name = j.name;
  c.config_hash = j.hash();
  c.shard = "1/2";
  c.next_batch = next;
  c.records = drawn(j, 5, next);
  Tallies t(1);
  for (const auto& r : c.records) t.add(r);
  c.reduction = t.save();
  return c;
}

TEST(Integrity, ACheckpointStandsWithinItsShardAndItsRecordsReplayToItsReduction) {
  const Job j = plain_job();
  EXPECT_EQ(checkpoint_problem(j, shard_checkpoint(j, 5)), "");
  EXPECT_EQ(checkpoint_problem(j, shard_checkpoint(j, 11)), "");
  EXPECT_EQ(checkpoint_problem(j, shard_checkpoint(j, 8)), "");
  Checkpoint c = shard_checkpoint(j, 8);
  c.next_batch = 12;
  EXPECT_EQ(checkpoint_problem(j, c),
            "it stands at batch 12, outside batches [5, 11) that shard 1/2 runs");
  c = shard_checkpoint(j, 8);
  c.records.pop_back();
  EXPECT_EQ(checkpoint_problem(j, c), "it holds 2 batch records for batches [5, 8)");
  c = shard_checkpoint(j, 8);
  c.records[0].tallies[0].moments.mean = 0.75;
  EXPECT_EQ(checkpoint_problem(j, c), "its batch records do not add up to its reduction");
  c = shard_checkpoint(j, 8);
  c.shard = "";
  EXPECT_EQ(checkpoint_problem(j, c),
            "its reduction holds 3 batches, but batches [0, 8) are 8");
  c = shard_checkpoint(j, 8);
  c.reduction = nlohmann::json::array();
  EXPECT_NE(checkpoint_problem(j, c).find("its reduction is not an integral's"),
            std::string::npos);
}

TEST(Integrity, AGridShardsCheckpointReplaysItsRecordsIntoTheirPoints) {
  // Two points of 5 batches of 100; shard 1/3 runs batches that span both,
  // and its records replay into the points by their index in the grid.
  Job j = plain_job();
  j.samples = 1000;
  j.integral().grid.names = {"a"};
  j.integral().grid.points = {{1.0}, {2.0}};
  j.integral().grid.point_samples = 500;
  const Shard shard{1, 3};
  const BatchRange range = batch_range(j, shard);
  ASSERT_LT(range.first, 5u);
  ASSERT_GT(range.end, 5u);
  Checkpoint c;
  c.name = j.name;
  c.config_hash = j.hash();
  c.shard = shard.str();
  c.next_batch = range.end;
  c.records = drawn(j, range.first, range.end);
  GridReduction g(j, 2, 5);
  for (std::uint64_t b = range.first; b < range.end; ++b) g.add_batch(b, c.records[b - range.first]);
  c.reduction = g.save();
  EXPECT_EQ(checkpoint_problem(j, c), "");
  c.records[0].tallies[0].moments.mean = 0.75;
  EXPECT_EQ(checkpoint_problem(j, c), "its batch records do not add up to its reduction");
}

TEST(Integrity, ComponentsShareTheirSamplesInRecordsAndReductions) {
  Job j = plain_job();
  j.integral().components = 3;
  j.integral().covariance = true;  // plain: the records carry their co-moments
  auto records = [&](std::uint64_t first, std::uint64_t end) {
    std::vector<BatchRecord> rs = drawn(j, first, end);
    for (auto& r : rs) {
      r.tallies.push_back(TallyRecord{{r.tallies[0].moments.n, 0.25, 1.0}, 0, 0});
      r.tallies.push_back(TallyRecord{{r.tallies[0].moments.n, 0.125, 0.5}, 0, 0});
      r.cross = {0.1, 0.2, 0.3};
    }
    return rs;
  };
  EXPECT_EQ(records_problem(j, 0, records(0, 11)), "");
  auto rs = records(0, 11);
  rs[3].tallies[2].moments.n -= 1;
  EXPECT_EQ(records_problem(j, 0, rs),
            "the record of batch 3 holds other samples for component 2 than for the first");
  rs = records(0, 11);
  rs[4].cross.pop_back();
  EXPECT_NE(records_problem(j, 0, rs).find("holds 2 co-moments of pairs of components"),
            std::string::npos);
  rs = records(0, 11);
  rs[5].tallies.pop_back();
  EXPECT_NE(records_problem(j, 0, rs).find("not the job's 3 components"), std::string::npos);
  // A shard's checkpoint of them: its records replay to its reduction,
  // co-moments included.
  Checkpoint c;
  c.name = j.name;
  c.config_hash = j.hash();
  c.shard = "1/2";
  c.next_batch = 8;
  c.records = records(5, 8);
  Tallies t = Tallies::with_covariance(3, true);
  for (const auto& r : c.records) t.add(r);
  c.reduction = t.save();
  EXPECT_EQ(checkpoint_problem(j, c), "");
  c.records[1].cross[2] = 0.5;
  EXPECT_EQ(checkpoint_problem(j, c), "its batch records do not add up to its reduction");
  c.reduction = Tallies(3).save();  // without the co-moments covariance needs
  EXPECT_NE(checkpoint_problem(j, c).find("not an integral's"), std::string::npos);
}

TEST(Integrity, APartCoversItsShardsBatchesAndNoOthers) {
  const Job j = plain_job();
  Part p;
  p.index = 1;
  p.count = 2;
  p.first = 5;
  p.end = 11;
  p.records = records_json(drawn(j, 5, 11));
  EXPECT_EQ(part_problem(j, p), "");
  p.requested_samples = 1099;
  EXPECT_EQ(part_problem(j, p), "");
  p.requested_samples = 1050;  // would not have been rounded
  EXPECT_NE(part_problem(j, p).find("do not round down"), std::string::npos);
  p.requested_samples = 0;
  p.first = 4;
  p.records = records_json(drawn(j, 4, 11));
  EXPECT_EQ(part_problem(j, p), "it covers batches [4, 11), but shard 1/2 of the job runs [5, 11)");
  p.first = 5;
  p.records = records_json(drawn(j, 5, 10));
  EXPECT_EQ(part_problem(j, p), "it holds 5 batch records for batches [5, 11)");
}

TEST(Seal, HoldsAcrossAParseAndDumpAndCatchesAnyChange) {
  nlohmann::json j = {{"name", "x"}, {"seconds", 0.1 + 0.2}, {"n", 7}, {"list", {1.5, -0.0}}};
  EXPECT_EQ(seal_of(j), Seal::Missing);
  seal_json(j);
  EXPECT_EQ(seal_of(j), Seal::Intact);
  EXPECT_EQ(seal_of(nlohmann::json::parse(j.dump(2))), Seal::Intact);
  seal_json(j);  // sealing again replaces the checksum
  EXPECT_EQ(seal_of(j), Seal::Intact);
  j["n"] = 8;
  EXPECT_EQ(seal_of(j), Seal::Broken);
}

TEST(Seal, CheckpointsCarryTheSameChecksum) {
  const auto path =
      std::filesystem::path(::testing::TempDir()) / "strata_seal" / "x.checkpoint.json";
  Checkpoint c;
  c.name = "x";
  c.config_hash = "0123456789abcdef";
  c.reduction = Tallies(1).save();
  write_checkpoint(path, c);
  std::ifstream in(path);
  const auto file = nlohmann::json::parse(in);
  EXPECT_EQ(file["checksum"], json_checksum(file["checkpoint"]));
}

}  // namespace
}  // namespace strata
