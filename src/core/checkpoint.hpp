#pragma once
// A job's checkpoint: where its run stands (the next batch and the merged
// reduction), saved atomically beside its result as <out>/<name>.checkpoint.json
// every few seconds and when the run is interrupted. A later `strata run` of
// the same job into the same out dir goes on from it and ends on exactly the
// bits of an uninterrupted run. The file carries the job's config hash (a
// checkpoint of another config is refused) and a checksum of its own content
// (a damaged or edited one is refused); what it holds is checked against
// the job before a run goes on from it (run/integrity.hpp), so that an edit
// with a recomputed checksum cannot carry impossible numbers into a result.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/record.hpp"

namespace strata {

struct Checkpoint {
  std::string name;
  std::string config_hash;
  std::string shard;  // "I/N" for a shard's run, "" for a whole job
  std::uint64_t next_batch = 0;
  // The job's Reduction (PreparedJob::restore reads it back), exact bits.
  nlohmann::json reduction;
  // A shard's per-batch records so far (its partial result needs them all).
  std::vector<BatchRecord> records;
  double seconds = 0;  // sampling time of the runs before
  std::uint64_t resumes = 0;
};

std::filesystem::path checkpoint_path(const std::filesystem::path& out_dir,
                                      const std::string& name);

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c);

// Throws std::runtime_error saying what is wrong (unreadable, not a strata
// checkpoint, checksum mismatch, seconds that are no time).
Checkpoint read_checkpoint(const std::filesystem::path& path);

}  // namespace strata
