#pragma once
// What a checkpoint or a partial result may hold, checked against the job it
// is of before a run goes on from it or a merge replays it. A checksum
// (core/hash.hpp) catches damage and edits; these catch what a checksum
// recomputed after an edit would pass: a batch beyond the job's or the
// shard's range, more samples than the batches drew, moments that are not
// finite, a reduction that is not its records' replay.
//
// Each returns "" when the content can be what it says, else why not, in
// words that name the batch or pixel at fault.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/checkpoint.hpp"
#include "core/record.hpp"
#include "core/shard.hpp"
#include "run/parts.hpp"
#include "strata/job.hpp"

namespace strata {

// The samples that batches [0, b) of `job` draw: an integral's in all, a
// render's per pixel.
std::uint64_t samples_before(const Job& job, std::uint64_t b);

// The batches a shard of `job` runs (all of them, over its share of the
// pixels, for a render), or the whole job's without a shard.
struct BatchRange {
  std::uint64_t first = 0, end = 0;
};
BatchRange batch_range(const Job& job, const std::optional<Shard>& shard);

// Records of an integral's batches [first, first + records.size()): one
// tally each, finite moments, and exactly the batch's samples in used plus
// NaN/Inf (rejection: candidates at least as many as samples kept).
std::string records_problem(const Job& job, std::uint64_t first,
                            const std::vector<BatchRecord>& records);

// A saved reduction of batches [first, next) of the job (a render's: its
// shard's pixels over passes [0, next)).
std::string reduction_problem(const Job& job, const std::optional<Shard>& shard,
                              const nlohmann::json& saved, std::uint64_t first,
                              std::uint64_t next);

// A checkpoint of this job and shard (name, hash and shard already match):
// next_batch within the shard's range, its reduction that of the batches
// before, and a shard's records their replay.
std::string checkpoint_problem(const Job& job, const Checkpoint& c);

// A part read from a partial result, against its embedded job: the
// shard's range and what its records (or a render's saved reduction) hold.
// An integral's part covers `range` when given (a sweep's remainder batch,
// which no shard's split of the job's batches is), else its shard's
// batch_range.
std::string part_problem(const Job& job, const Part& part,
                         const std::optional<BatchRange>& range = std::nullopt);

}  // namespace strata
