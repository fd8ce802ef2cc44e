#pragma once
// The one batch loop, for every kind of job and for run and sweep alike: a
// range of a prepared job's batches (a shard's, or a sweep point's), from a
// checkpoint or afresh, with checkpoints saved on a cadence, a stop when
// asked (a signal), a stop at the job's target error, and progress.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "core/checkpoint.hpp"
#include "core/kind.hpp"

namespace strata {

struct LoopOptions {
  // The batches to run, [first, end) of the job's (end clamped to them).
  std::uint64_t first = 0;
  std::uint64_t end = UINT64_MAX;
  // Go on from a checkpoint of this range instead of from `first`.
  std::optional<Checkpoint> resume;
  // Where to save checkpoints ("" for none), and the seconds between them
  // (0: only when stopped). Only kinds that resume are checkpointed.
  std::filesystem::path checkpoint;
  double checkpoint_interval = 0;
  std::string shard;  // "I/N" for a shard's run, recorded in its checkpoint
  // Keep each batch's record (a shard's partial result holds them).
  bool keep_records = false;
  // Polled after each launch: true stops the run there.
  std::function<bool()> stop;
  // After each launch: work done and in all, in samples.
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;
};

struct LoopOutcome {
  // Of the batches merged; complete when the range ran to its end or the
  // job met its target.
  Result result;
  std::unique_ptr<Reduction> reduction;
  std::vector<BatchRecord> records;  // the range's, with keep_records
  std::uint64_t first = 0, end = 0;  // the range, clamped
  bool checkpointed = false;         // stopped, and a checkpoint saved (a finished run
                                     // leaves its checkpoint for the caller to delete)
};

// Runs the range; merges into `from` (the batches before `first`) when
// given, else into a fresh reduction. Throws what the kind throws.
LoopOutcome run_batches(PreparedJob& job, const LoopOptions& options,
                        const Reduction* from = nullptr);

}  // namespace strata
