#pragma once
// The kind interface: what every kind of job (integrate, render; grids
// of integrals later) gives the engine once it is prepared, so that one batch
// loop (run/batch_loop.hpp) runs, checkpoints, shards, stops and reports any
// of them. A kind plugs in with a class deriving from PreparedJob and a line
// in run/kinds.cpp that prepares it.
//
// Invariant: batches merge into a Reduction in batch order, always; so
// where a run is split (launches, resumes, shards, sweep points) never
// changes the bits of its result.
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/record.hpp"
#include "core/shard.hpp"
#include "strata/result.hpp"

namespace strata {

// What a kind's batches allow.
struct Capabilities {
  bool shard = false;   // batches independent: a range of them can run anywhere
  bool resume = false;  // its Reduction saves and restores exactly
  bool target = false;  // it can stop after the batch that meets a target error
};

// The state a job's batches merge into, in batch order.
class Reduction {
 public:
  virtual ~Reduction() = default;
  virtual std::uint64_t merged() const = 0;  // batches merged so far
  // A record of this job's kind (a shard's, replayed by merge).
  virtual void add(const BatchRecord& record) = 0;
  // Exact bits, for a checkpoint; restore() on the prepared job reads them back.
  virtual nlohmann::json save() const = 0;
  virtual std::unique_ptr<Reduction> clone() const = 0;
};

// Called by PreparedJob::run. batch: after batch b merged into the
// reduction (with what it contributed); true ends the run there, so where it
// stops depends on the batches alone. launch: after each launch, with the
// work done so far in the range (samples); false stops the run after the
// launches in flight: the batches they finish may merge, a batch they leave
// unfinished does not. Launches are sized in seconds (core/launch_pacer.hpp)
// and may end inside a batch, so `launch` may come with no batch merged
// since the last call; the loop's stops and checkpoints come no later than
// a launch after they are due.
struct BatchHooks {
  std::function<bool(std::uint64_t b, const BatchRecord& record, const Reduction& r)> batch;
  std::function<bool(std::uint64_t done, std::uint64_t total)> launch;
};

// How the kernel of a prepared job came about.
struct BuildInfo {
  double seconds = 0;
  int lanes = 1;                   // per work-item: 1 scalar, 8 or 16 vector
  std::string cache = "compiled";  // "compiled", "disk" or "memory"
};

class PreparedJob {
 public:
  virtual ~PreparedJob() = default;
  virtual const Job& job() const = 0;
  // Its batches: sample batches, vegas iterations, render passes.
  virtual std::uint64_t batches() const = 0;
  // Tallies per batch record: 1 for an integral.
  virtual std::size_t tallies() const { return 1; }
  virtual Capabilities can() const = 0;
  // What `strata check` says of it, e.g. "40 batches, stratified, double, 8 lanes".
  virtual std::string describe() const = 0;
  virtual const BuildInfo& build() const = 0;
  // Work a run does before its first batch, kept out of its sampling time
  // (a first launch that finishes the driver's compile; a tabulation pilot).
  virtual void warm_up() = 0;
  // The same program for another job that differs only in what the program
  // does not depend on (samples, batch, seed): a sweep's points.
  virtual std::unique_ptr<PreparedJob> rebind(const Job& job) const = 0;
  // Why this kind cannot run `job`, the same program at other samples (a
  // sweep's point), or "" when it can.
  virtual std::string refusal(const Job& job) const = 0;
  // A kind whose tallies do not depend on one another (an image's pixels)
  // shards over them instead of over batches: the part of this job that
  // shard `s` runs, every batch over its share of the tallies, whose saved
  // reduction is the shard's partial result. nullptr: it shards over
  // batches, and its partial results carry their batches' records.
  virtual std::unique_ptr<PreparedJob> tally_shard(const Shard&) const { return nullptr; }

  virtual std::unique_ptr<Reduction> start() const = 0;
  // Throws std::runtime_error when `saved` is not a reduction of this kind.
  virtual std::unique_ptr<Reduction> restore(const nlohmann::json& saved) const = 0;
  // Runs batches [first, end) (end clamped to batches()) into r, which holds
  // exactly the batches before `first`; returns the first batch not merged.
  virtual std::uint64_t run(std::uint64_t first, std::uint64_t end, Reduction& r,
                            const BatchHooks& hooks) = 0;
  // Samples drawn by batches [first, end), for progress.
  virtual std::uint64_t work(std::uint64_t first, std::uint64_t end) const = 0;
  // Whether the reduction meets the job's target error (false without one).
  virtual bool target_met(const Reduction& r) const = 0;
  // The result of the batches merged into r: estimate, warnings, and what
  // the kind adds; the caller fills in timings and provenance.
  virtual Result result(const Reduction& r) const = 0;
};

}  // namespace strata
