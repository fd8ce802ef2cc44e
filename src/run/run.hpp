#pragma once
// Running a prepared job into an out dir, as `strata run` does and as any
// driver (an MPI rank, a Python module) would: go on from its checkpoint,
// run its range (a shard's, or all of it) through the batch loop, write its
// result atomically (a shard's partial with its records), and only then
// delete the checkpoint. Prints nothing; returns what happened.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "core/checkpoint.hpp"
#include "core/kind.hpp"
#include "core/shard.hpp"

namespace strata {

struct RunSettings {
  std::filesystem::path out_dir = "results";
  std::optional<Shard> shard;
  // Seconds between checkpoints of a running job; 0: only when stopped.
  double checkpoint_interval = 5;
  std::function<bool()> stop;  // polled after each launch
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;
};

struct JobRun {
  Result result;
  std::uint64_t first = 0, end = 0;  // the range run (a shard's)
  bool resumed = false;
  std::uint64_t resumed_at = 0;  // the batch it went on from
  // Where the result went; empty when the run stopped before its end (then
  // `checkpoint` holds where it stands, if the kind resumes).
  std::filesystem::path written;
  std::filesystem::path checkpoint;
};

// The checkpoint of `job` in out_dir to go on from, if there is one that
// fits (none with `restart`). Throws std::runtime_error, with the fix, for
// one that must not be used (damaged, of another config or shard).
std::optional<Checkpoint> find_checkpoint(const std::filesystem::path& out_dir, const Job& job,
                                          const std::string& shard, bool restart);

// Throws std::runtime_error when a shard's partial result would replace
// another shard's: each shard writes <out>/<name>.json, so shards need out
// dirs of their own.
void check_partial_target(const std::filesystem::path& out_dir, const Job& job,
                          const std::optional<Shard>& shard);

// Why the job cannot run as asked (a shard of a kind that does not shard),
// or "" when it can.
std::string refusal(const PreparedJob& job, const std::optional<Shard>& shard);

// Why a complete result's estimate or standard error is not a finite
// number (the cause, for the user), or "" when both are: run_job fails the
// job with it rather than write such a result.
std::string nonfinite_result(const Result& r);

JobRun run_job(PreparedJob& job, const RunSettings& settings,
               const std::optional<Checkpoint>& from);

}  // namespace strata
