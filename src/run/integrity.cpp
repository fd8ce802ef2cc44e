#include "run/integrity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/comoments.hpp"
#include "core/exact_json.hpp"
#include "core/tallies.hpp"
#include "integrate/grid_job.hpp"
#include "integrate/integrate_job.hpp"
#include "integrate/integrate_source.hpp"
#include "render/image_reduction.hpp"

namespace strata {
namespace {

std::string str(std::uint64_t v) { return std::to_string(v); }
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool is_count(double n) { return std::isfinite(n) && n >= 0 && n == std::floor(n); }

// What is wrong with moments, as "has ...", or "".
std::string moments_problem(const Moments& m) {
  if (!is_count(m.n)) return "has a sample count of " + num(m.n);
  if (!std::isfinite(m.mean)) return "has a mean of " + num(m.mean);
  if (!(std::isfinite(m.m2) && m.m2 >= 0)) return "has a sum of squared deviations of " + num(m.m2);
  return "";
}

bool rejection(const Job& job) {
  return !job.is_render() && job.integral().importance.method == Importance::Method::Rejection;
}

// Candidates drawn against samples kept, as "counts ...", or "": only
// rejection draws more than it keeps.
std::string attempts_problem(const Job& job, std::uint64_t attempts, std::uint64_t kept) {
  if (rejection(job) && attempts < kept)
    return "counts " + str(attempts) + " candidates for " + str(kept) + " samples kept";
  if (!rejection(job) && attempts != 0)
    return "counts " + str(attempts) + " rejection candidates, but the job does not reject";
  return "";
}

std::string tally_problem(const Job& job, const ReducerState& s, std::uint64_t first,
                          std::uint64_t next);

// One integral's saved tallies (a grid point's, or the job's), holding
// batches [first, next) among its own: one reducer's state, or one per
// component that share their samples (the first counts the NaN or Inf ones
// and the candidates) with, for covariance, their pairs' co-moments.
std::string integral_problem(const Job& job, const nlohmann::json& saved, std::uint64_t first,
                             std::uint64_t next) {
  const auto k = static_cast<std::size_t>(job.integral().components);
  Tallies t;
  try {
    t = restore_integral_tallies(job, saved);
  } catch (const std::exception& e) {
    return std::string("its reduction is not an integral's (") + e.what() + ")";
  }
  if (k == 1) return tally_problem(job, t[0].state(), first, next);
  for (std::size_t c = 0; c < k; ++c) {
    ReducerState s = t[c].state();
    if (c > 0) {
      const ReducerState& s0 = t[0].state();
      if (s.nonfinite != 0 || s.attempts != 0)
        return "component " + str(c) + ": its reduction counts NaN or Inf samples or "
               "candidates, which only the first component keeps";
      if (s.samples.n != s0.samples.n || s.count != s0.count)
        return "component " + str(c) + ": its reduction holds other samples than the first "
               "component's";
      s.nonfinite = s0.nonfinite;
      s.attempts = s0.attempts;
    }
    if (auto why = tally_problem(job, s, first, next); !why.empty())
      return "component " + str(c) + ": " + why;
  }
  for (const auto* v : {&t.batch_comoments(), &t.sample_comoments()})
    for (double x : *v)
      if (!std::isfinite(x)) return "its reduction has a co-moment of " + num(x);
  return "";
}

std::string tallies_problem(const Job& job, const nlohmann::json& saved, std::uint64_t first,
                            std::uint64_t next) {
  if (job.sampler == Sampler::Vegas) return "a vegas job's iterations are never saved";
  const Grid& g = job.integral().grid;
  if (g.empty()) return integral_problem(job, saved, first, next);
  if (!saved.is_array() || saved.size() != g.size())
    return "its reduction is not an integral's (it does not hold a tally for each of the "
           "grid's " + str(g.size()) + " points)";
  // A grid's point p holds the batches of [first, next) among its own; a
  // point of one component saves its reducer's state alone.
  const std::uint64_t per = g.point_samples / job.batch;
  const bool one = job.integral().components == 1;
  for (std::size_t p = 0; p < g.size(); ++p) {
    const std::uint64_t lo = std::max<std::uint64_t>(first, p * per);
    const std::uint64_t hi = std::min<std::uint64_t>(next, (p + 1) * per);
    const nlohmann::json point = one ? nlohmann::json::array({saved[p]}) : saved[p];
    std::uint64_t upto = std::max(lo, hi);
    if (job.has_target()) {
      // A point that met its target stopped there, before its ceiling.
      try {
        const Tallies t = restore_integral_tallies(job, point);
        if (t.merged() < upto - lo && tallies_target_met(job, t)) upto = lo + t.merged();
      } catch (const std::exception&) {
        // integral_problem says what is wrong with it
      }
    }
    if (auto why = integral_problem(job, point, lo, upto); !why.empty())
      return "grid point " + str(p) + ": " + why;
  }
  return "";
}

std::string tally_problem(const Job& job, const ReducerState& s, std::uint64_t first,
                          std::uint64_t next) {
  if (s.count != next - first)
    return "its reduction holds " + str(s.count) + " batches, but batches [" + str(first) + ", " +
           str(next) + ") are " + str(next - first);
  if (s.nonempty > s.count)
    return "its reduction has " + str(s.nonempty) + " batches with samples of " + str(s.count);
  if (auto why = moments_problem(s.samples); !why.empty()) return "its reduction " + why;
  if (auto why = moments_problem(s.batches); !why.empty())
    return "its reduction's batch means " + why;
  if (s.batches.n != s.samples.n)
    return "its reduction's batches weigh " + num(s.batches.n) + " samples, its samples are " +
           num(s.samples.n);
  const std::uint64_t drawn = samples_before(job, next) - samples_before(job, first);
  const auto used = static_cast<std::uint64_t>(s.samples.n);
  if (used + s.nonfinite != drawn)
    return "its reduction counts " + str(used) + " samples used and " + str(s.nonfinite) +
           " NaN or Inf, but batches [" + str(first) + ", " + str(next) + ") drew " + str(drawn);
  if (auto why = attempts_problem(job, s.attempts, drawn); !why.empty())
    return "its reduction " + why;
  return "";
}

// A render's saved reduction: its shard's rows of pixels, each with the
// samples of the passes before `next` (at most, for an adaptive render,
// whose pixels stop at their target). Without `next`, of all its passes:
// a partial's job is its resolved description, which leaves the pass size
// out (it changes no bits), so only the samples per pixel are known.
std::string image_problem(const Job& job, const std::optional<Shard>& shard,
                          const nlohmann::json& saved, std::optional<std::uint64_t> next) {
  const Render& r = job.render();
  const auto h = static_cast<std::uint64_t>(r.height), w = static_cast<std::uint64_t>(r.width);
  // render/render_job.cpp's tally_shard: a shard's rows are Shard's split of the height.
  const std::uint64_t first_row = shard ? shard->first_batch(h) : 0;
  const std::uint64_t end_row = shard ? shard->end_batch(h) : h;
  ImageReduction img;
  try {
    img = ImageReduction::restore(saved, (end_row - first_row) * w, first_row * w);
  } catch (const std::exception& e) {
    return std::string("its reduction is not this render's (") + e.what() + ")";
  }
  if (next && img.merged() != *next)
    return "its image holds " + str(img.merged()) + " passes, not " + str(*next);
  const auto spp = static_cast<double>(next ? samples_before(job, *next) : job.samples);
  const bool adaptive = job.target_rel.has_value();
  for (std::uint64_t i = 0; i < img.pixels(); ++i) {
    const double* p = img.pixel(i);
    const std::string at = "pixel " + str(img.first_pixel() + i) + " ";
    const double n = p[STRATA_PIXEL_N], bad = p[STRATA_PIXEL_NONFINITE];
    if (!is_count(n) || !is_count(bad))
      return at + "counts " + num(n) + " samples and " + num(bad) + " NaN or Inf";
    if (adaptive ? n + bad > spp : n + bad != spp)
      return at + "holds " + num(n + bad) + " samples, but " + str(img.merged()) +
             (img.merged() == 1 ? " pass" : " passes") + " drew " + num(spp) +
             (adaptive ? " at most" : "");
    for (int c = 0; c < 4; ++c) {
      const Moments m{n, p[STRATA_PIXEL_MEAN + c], p[STRATA_PIXEL_M2 + c]};
      if (auto why = moments_problem(m); !why.empty()) return at + why;
    }
  }
  return "";
}

}  // namespace

std::uint64_t samples_before(const Job& job, std::uint64_t b) {
  if (b >= job.batches()) return job.samples;
  return std::min(b * job.batch, job.samples);
}

BatchRange batch_range(const Job& job, const std::optional<Shard>& shard) {
  const std::uint64_t batches = job.batches();
  // A render shards over its pixels: every shard runs every pass.
  if (!shard || job.is_render()) return {0, batches};
  return {shard->first_batch(batches), shard->end_batch(batches)};
}

std::string records_problem(const Job& job, std::uint64_t first,
                            const std::vector<BatchRecord>& records) {
  if (job.is_render()) return records.empty() ? "" : "a render's passes carry no batch records";
  if (first + records.size() > job.batches())
    return "it holds records up to batch " + str(first + records.size()) + " of a job of " +
           str(job.batches());
  for (std::size_t i = 0; i < records.size(); ++i) {
    const std::uint64_t b = first + i;
    const std::string at = "the record of batch " + str(b) + " ";
    const auto k = static_cast<std::size_t>(job.integral().components);
    if (records[i].tallies.size() != k)
      return at + "holds " + str(records[i].tallies.size()) + " tallies, not the job's " +
             (k == 1 ? std::string("one") : str(k) + " components");
    if (records[i].cross.size() != (integrate_cross(job) ? component_pairs(k) : 0))
      return at + "holds " + str(records[i].cross.size()) +
             " co-moments of pairs of components, not the job's " +
             str(integrate_cross(job) ? component_pairs(k) : 0);
    const TallyRecord& t = records[i].tallies[0];
    for (std::size_t c = 1; c < k; ++c) {
      const TallyRecord& o = records[i].tallies[c];
      if (o.moments.n != t.moments.n || o.nonfinite != 0 || o.attempts != 0)
        return at + "holds other samples for component " + str(c) + " than for the first";
      if (auto why = moments_problem(o.moments); !why.empty())
        return at + "component " + str(c) + " " + why;
    }
    for (double c : records[i].cross)
      if (!std::isfinite(c)) return at + "has a co-moment of " + num(c);
    if (auto why = moments_problem(t.moments); !why.empty()) return at + why;
    const std::uint64_t drawn = samples_before(job, b + 1) - samples_before(job, b);
    const auto used = static_cast<std::uint64_t>(t.moments.n);
    if (used + t.nonfinite != drawn)
      return at + "counts " + str(used) + " samples used and " + str(t.nonfinite) +
             " NaN or Inf, but the batch drew " + str(drawn);
    if (auto why = attempts_problem(job, t.attempts, drawn); !why.empty()) return at + why;
  }
  return "";
}

std::string reduction_problem(const Job& job, const std::optional<Shard>& shard,
                              const nlohmann::json& saved, std::uint64_t first,
                              std::uint64_t next) {
  if (job.is_render()) return image_problem(job, shard, saved, next);
  return tallies_problem(job, saved, first, next);
}

std::string checkpoint_problem(const Job& job, const Checkpoint& c) {
  std::optional<Shard> shard;
  if (!c.shard.empty()) {
    std::string why;
    shard = parse_shard(c.shard, &why);
    if (!shard) return "its shard: " + why;
  }
  const BatchRange range = batch_range(job, shard);
  if (c.next_batch < range.first || c.next_batch > range.end)
    return "it stands at batch " + str(c.next_batch) + ", outside batches [" + str(range.first) +
           ", " + str(range.end) + ") that " +
           (shard ? "shard " + shard->str() + " runs" : std::string("the job has"));
  if (auto why = reduction_problem(job, shard, c.reduction, range.first, c.next_batch);
      !why.empty())
    return why;
  // Only a shard of an integral keeps its batches' records (its partial
  // result carries them); they must replay to the reduction beside them.
  if (!shard || job.is_render())
    return c.records.empty() ? "" : "it holds batch records, which only a shard's run keeps";
  if (c.records.size() != c.next_batch - range.first)
    return "it holds " + str(c.records.size()) + " batch records for batches [" +
           str(range.first) + ", " + str(c.next_batch) + ")";
  if (auto why = records_problem(job, range.first, c.records); !why.empty()) return why;
  // A grid's batches go to their points by their index in the whole grid.
  const std::unique_ptr<Reduction> replay = integrate_reduction(job);
  auto* grid = dynamic_cast<GridReduction*>(replay.get());
  for (std::size_t i = 0; i < c.records.size(); ++i)
    if (grid)
      grid->add_batch(range.first + i, c.records[i]);
    else
      replay->add(c.records[i]);
  if (replay->save() != c.reduction) return "its batch records do not add up to its reduction";
  return "";
}

std::string part_problem(const Job& job, const Part& part,
                         const std::optional<BatchRange>& covers) {
  const Shard shard{part.index, part.count};
  if (job.is_render()) {
    // Every pass over its rows (how many, the job leaves out).
    if (!part.records.is_array() || !part.records.empty())
      return "a render's passes carry no batch records";
    if (part.first != 0 || !part.reduction.is_object() ||
        part.reduction.value("passes", std::uint64_t{0}) != part.end)
      return "it covers passes [" + str(part.first) + ", " + str(part.end) +
             "), not every pass its image holds";
    return image_problem(job, shard, part.reduction, std::nullopt);
  }
  const BatchRange range = covers ? *covers : batch_range(job, shard);
  if (part.first != range.first || part.end != range.end)
    return "it covers batches [" + str(part.first) + ", " + str(part.end) + "), but shard " +
           shard.str() + " of the job runs [" + str(range.first) + ", " + str(range.end) + ")";
  if (part.requested_samples != 0 && part.requested_samples <= job.samples)
    return "it says " + str(part.requested_samples) +
           " samples were asked for, which do not round down to the job's " + str(job.samples);
  std::vector<BatchRecord> records;
  try {
    records = records_from_json(part.records);
  } catch (const std::exception& e) {
    return std::string("its batch records do not read (") + e.what() + ")";
  }
  if (!part.reduction.is_null()) return "an integral's shard carries records, not a reduction";
  if (records.size() != range.end - range.first)
    return "it holds " + str(records.size()) + " batch records for batches [" + str(range.first) +
           ", " + str(range.end) + ")";
  return records_problem(job, range.first, records);
}

}  // namespace strata
