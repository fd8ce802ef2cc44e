#pragma once
// A shard's part of a job: the job it ran (resolved), a range of its
// batches, and their records. It is the one partial-result format: a
// sharded run's <name>.json holds one at its top level, a sharded sweep's
// <name>.sweep.json one per point, series and remainder batch; `strata
// merge` joins the parts of each job with one completeness check and
// replays their records in batch order.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/record.hpp"
#include "core/shard.hpp"
#include "strata/job.hpp"

namespace strata {

struct Part {
  std::string file;  // where it was read from, for messages
  nlohmann::json job;
  std::string hash;  // the job's config hash
  std::uint64_t index = 0, count = 1;
  std::uint64_t first = 0, end = 0;
  // What the config asked for when the job's samples were rounded down to
  // whole batches (Job::requested_samples, which resolved() leaves out), so
  // that a merged result warns as the unsharded one does; else 0.
  std::uint64_t requested_samples = 0;
  nlohmann::json records;
  // A shard of a kind that shards over its tallies: its saved reduction
  // (null otherwise).
  nlohmann::json reduction;
};

// {"job", "config_hash", "requested_samples", "shard": {index, count,
// first_batch, end_batch}, "records"}: the fields of a part, to merge into a
// file's JSON.
nlohmann::json part_json(const Job& job, const Shard& shard, std::uint64_t first, std::uint64_t end,
                         const std::vector<BatchRecord>& records);
// Throws std::runtime_error on fields missing or out of range.
Part part_from_json(const nlohmann::json& j, const std::string& file);

// The parts sorted by shard, once each checked to be of one config and
// one shard count, each shard at most once (with every_shard, exactly
// once); throws std::runtime_error naming what is wrong.
std::vector<Part> check_parts(std::vector<Part> parts, bool every_shard);

// The records of batches [first, end) of one job from its parts, which must
// be of one config and one shard count, each shard at most once (with
// every_shard, exactly once), and tile the range; throws std::runtime_error
// naming what is missing, repeated or foreign otherwise.
std::vector<BatchRecord> join_parts(std::vector<Part> parts, std::uint64_t first, std::uint64_t end,
                                    bool every_shard);

}  // namespace strata
