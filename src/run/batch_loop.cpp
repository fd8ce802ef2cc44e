#include "run/batch_loop.hpp"

#include <algorithm>
#include <chrono>

namespace strata {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

LoopOutcome run_batches(PreparedJob& job, const LoopOptions& o, const Reduction* from) {
  LoopOutcome out;
  out.end = std::min(o.end, job.batches());
  out.first = std::min(o.first, out.end);
  const bool checkpoints = job.can().resume && !o.checkpoint.empty();

  Checkpoint ck;
  ck.name = job.job().name;
  ck.config_hash = job.job().hash();
  ck.shard = o.shard;
  ck.next_batch = out.first;
  if (o.resume) {
    ck = *o.resume;
    ++ck.resumes;
    out.reduction = job.restore(ck.reduction);
    out.records = ck.records;
    // The resume is on disk before the first batch: a run killed before its
    // next save still counts in `resumes`.
    if (checkpoints) write_checkpoint(o.checkpoint, ck);
  } else {
    out.reduction = from ? from->clone() : job.start();
  }
  const double prior = ck.seconds;
  std::uint64_t next = ck.next_batch;
  const bool target = job.job().has_target() && job.can().target;
  bool met = false;

  const auto t0 = Clock::now();
  auto last_save = t0;
  std::uint64_t saved = next;  // the batch the last checkpoint (or the start) is at
  auto save = [&] {
    saved = next;
    ck.next_batch = next;
    ck.reduction = out.reduction->save();
    ck.records = out.records;
    ck.seconds = prior + seconds_since(t0);
    write_checkpoint(o.checkpoint, ck);
    last_save = Clock::now();
  };
  BatchHooks hooks;
  hooks.batch = [&](std::uint64_t b, const BatchRecord& rec, const Reduction& r) {
    next = b + 1;
    if (o.keep_records) out.records.push_back(rec);
    met = target && job.target_met(r);
    return met;
  };
  const std::uint64_t base = job.work(out.first, next);
  const std::uint64_t total = job.work(out.first, out.end);
  hooks.launch = [&](std::uint64_t done, std::uint64_t) {
    if (o.progress) o.progress(base + done, total);
    if (o.stop && o.stop()) return false;
    // Launches may end inside a batch: a checkpoint waits for one more
    // batch than the last holds, since only whole batches are saved.
    if (checkpoints && o.checkpoint_interval > 0 && next > saved &&
        std::chrono::duration<double>(Clock::now() - last_save).count() >= o.checkpoint_interval)
      save();
    return true;
  };
  next = job.run(next, out.end, *out.reduction, hooks);
  const double seconds = seconds_since(t0);

  out.result = job.result(*out.reduction);
  out.result.complete = met || next >= out.end;
  out.result.next_batch = next;
  out.result.seconds = prior + seconds;
  out.result.resumes = ck.resumes;
  // A finished run's checkpoint is the caller's to delete, once its result
  // is safely written.
  if (!out.result.complete && checkpoints) {
    save();
    out.checkpointed = true;
  }
  return out;
}

}  // namespace strata
