#include "run/run.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/exact_json.hpp"
#include "run/batch_loop.hpp"
#include "run/grid_output.hpp"
#include "run/image_output.hpp"
#include "run/integrity.hpp"
#include "run/parts.hpp"
#include "run/result_json.hpp"

namespace strata {

namespace fs = std::filesystem;

std::optional<Checkpoint> find_checkpoint(const fs::path& out_dir, const Job& job,
                                          const std::string& shard, bool restart) {
  const fs::path path = checkpoint_path(out_dir, job.name);
  std::error_code ec;
  if (!fs::exists(path, ec) || restart) return std::nullopt;
  const std::string fix = "; delete it, or run with --restart to start this job afresh";
  Checkpoint c;
  try {
    c = read_checkpoint(path);
  } catch (const std::exception& e) {
    throw std::runtime_error("checkpoint " + path.string() + " is refused: " + e.what() + fix);
  }
  // Each message says what differs, with both values.
  if (c.name != job.name)
    throw std::runtime_error("checkpoint " + path.string() + " was written for job '" + c.name +
                             "', not for job '" + job.name + "'" + fix);
  if (c.config_hash != job.hash())
    throw std::runtime_error("checkpoint " + path.string() + " was written for config hash " +
                             c.config_hash + ", but job '" + job.name + "' now has hash " +
                             job.hash() + " (its config, seed or samples changed)" + fix);
  if (c.shard != shard)
    throw std::runtime_error(
        "checkpoint " + path.string() + " belongs to " +
        (c.shard.empty() ? std::string("an unsharded run") : "shard " + c.shard) + ", not to " +
        (shard.empty() ? "an unsharded run" : "shard " + shard) + fix);
  // A checksum recomputed after an edit passes; what it holds must still
  // be a point of this job's run.
  if (const std::string why = checkpoint_problem(job, c); !why.empty())
    throw std::runtime_error("checkpoint " + path.string() + " is refused: " + why + fix);
  return c;
}

void check_partial_target(const fs::path& out_dir, const Job& job,
                          const std::optional<Shard>& shard) {
  const fs::path path = out_dir / (job.name + ".json");
  std::ifstream in(path);
  if (!in || !shard) return;
  try {
    const auto r = nlohmann::json::parse(in);
    if (r.value("partial", false) && r.contains("shard") &&
        r["shard"].value("index", std::uint64_t{0}) != shard->index)
      throw std::runtime_error(path.string() + " holds the partial result of shard " +
                               std::to_string(r["shard"]["index"].get<std::uint64_t>()) + "/" +
                               std::to_string(r["shard"]["count"].get<std::uint64_t>()) +
                               "; give each shard its own --out directory");
  } catch (const nlohmann::json::exception&) {
    // Not a partial result: an ordinary result is replaced as usual.
  }
}

std::string refusal(const PreparedJob& job, const std::optional<Shard>& shard) {
  if (!shard) return "";
  if (!job.can().shard)
    return "a " + std::string(to_string(job.job().sampler)) +
           " job cannot be sharded: each iteration trains the next; run it whole, or shard a job "
           "with another sampler";
  // A job-wide target stops on every batch before; a render's adaptive
  // target is each pixel's own, which its shard holds whole.
  if (job.job().has_target() && job.can().target)
    return "a job with a target error cannot be sharded: where it stops depends on every batch "
           "before; run it whole, or drop target_rel_error/target_abs_error";
  return "";
}

namespace {

// The samples themselves were finite (the others are left out), so what
// overflowed is their sum or the sum of their squares.
std::string nonfinite_one(const Result& r, const Estimate& e) {
  if (std::isfinite(e.estimate) && std::isfinite(e.standard_error)) return "";
  std::ostringstream os;
  os.precision(2);
  if (std::isfinite(e.estimate)) {
    // The mean is finite: it says how large the values are.
    const double scale = r.job.estimate_scale();
    const double mean = scale != 0 ? std::abs(e.estimate / scale) : std::abs(e.estimate);
    os << "the standard error is not a finite number: the integrand's values reach ~" << mean
       << ", whose squares overflow double (above ~1.3e154); scale the integrand down and the "
          "result up";
  } else {
    os << "the estimate is not a finite number: the sum of the integrand's values (times the "
          "domain's volume) overflows double (above ~1.8e308); scale the integrand down";
  }
  return os.str();
}

}  // namespace

std::string nonfinite_result(const Result& r) {
  if (r.components) {
    for (std::size_t k = 0; k < r.components->components.size(); ++k)
      if (std::string why = nonfinite_one(r, r.components->components[k]); !why.empty())
        return "component " + std::to_string(k) + ": " + why;
    return "";
  }
  if (!r.grid) return nonfinite_one(r, r.estimate);
  // A shard's points outside its batches have none to judge.
  for (std::size_t p = 0; p < r.grid->points.size(); ++p) {
    if (!r.grid->points[p].batches) continue;
    if (r.grid->components.empty()) {
      if (std::string why = nonfinite_one(r, r.grid->points[p]); !why.empty())
        return "at grid point " + std::to_string(p) + ": " + why;
      continue;
    }
    const auto& c = r.grid->components[p].components;
    for (std::size_t k = 0; k < c.size(); ++k)
      if (std::string why = nonfinite_one(r, c[k]); !why.empty())
        return "at grid point " + std::to_string(p) + ", component " + std::to_string(k) + ": " +
               why;
  }
  return "";
}


JobRun run_job(PreparedJob& whole, const RunSettings& s, const std::optional<Checkpoint>& from) {
  const Job& j = whole.job();
  // A shard of a kind that shards over its tallies runs all of its batches
  // over its share of them; any other shard, its range of the batches.
  const std::unique_ptr<PreparedJob> share = s.shard ? whole.tally_shard(*s.shard) : nullptr;
  PreparedJob& job = share ? *share : whole;
  LoopOptions lo;
  const std::uint64_t batches = job.batches();
  lo.first = s.shard && !share ? s.shard->first_batch(batches) : 0;
  lo.end = s.shard && !share ? s.shard->end_batch(batches) : batches;
  lo.resume = from;
  lo.checkpoint = checkpoint_path(s.out_dir, j.name);
  lo.checkpoint_interval = s.checkpoint_interval;
  lo.shard = s.shard ? s.shard->str() : "";
  lo.keep_records = s.shard.has_value() && !share;
  lo.stop = s.stop;
  lo.progress = s.progress;
  LoopOutcome o = run_batches(job, lo);

  JobRun run;
  run.first = o.first;
  run.end = o.end;
  run.resumed = from.has_value();
  run.resumed_at = from ? from->next_batch : 0;
  run.result = std::move(o.result);
  if (!run.result.complete) {
    if (o.checkpointed) run.checkpoint = lo.checkpoint;
    return run;
  }
  if (run.result.estimate.used == 0 && o.end > o.first)
    throw std::runtime_error(
        run.result.components
            ? "every sample had a NaN or Inf component; no estimate (a component the integrand "
              "does not write reads NaN: set every out[0] .. out[" +
                  std::to_string(run.result.components->components.size() - 1) + "])"
            : "every sample was NaN or Inf; no estimate");
  if (const std::string why = nonfinite_result(run.result); !why.empty())
    throw std::runtime_error(why);
  // The images first: a result file says its images are there.
  if (run.result.image && !s.shard) write_image_outputs(s.out_dir, j, *run.result.image);
  if (run.result.grid && !s.shard) write_grid_outputs(s.out_dir, j, *run.result.grid);
  nlohmann::json r = result_json(run.result);
  if (s.shard) {
    r.update(part_json(j, *s.shard, o.first, o.end, o.records));
    if (share) r["reduction"] = o.reduction->save();
    r["partial"] = true;
  }
  run.written = write_result(s.out_dir, j.name, r);
  std::error_code ec;
  fs::remove(lo.checkpoint, ec);
  return run;
}

}  // namespace strata
