#pragma once
// Shards split one job's batches over independent processes (cluster array
// tasks). The assignment is fixed and contiguous: of a job's B batches, shard
// I of N runs [floor(I*B/N), floor((I+1)*B/N)). Each shard writes a partial
// result with its per-batch records; `strata merge` replays them in batch
// order, which is exactly the reduction an unsharded run does.
#include <cstdint>
#include <optional>
#include <string>

namespace strata {

struct Shard {
  std::uint64_t index = 0;  // 0-based, as Slurm's SLURM_ARRAY_TASK_ID with --array=0-(N-1)
  std::uint64_t count = 1;

  std::string str() const;  // "I/N"
  std::uint64_t first_batch(std::uint64_t batches) const;
  std::uint64_t end_batch(std::uint64_t batches) const;
};

// The most shards a job may be split into.
constexpr std::uint64_t kMaxShards = 1'000'000;

// Parses "I/N" with 0 <= I < N <= kMaxShards; nullopt and *why, which says
// what is wrong, on anything else.
std::optional<Shard> parse_shard(const std::string& text, std::string* why);

}  // namespace strata
