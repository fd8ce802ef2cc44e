#pragma once
// The rows `strata compare` prints: one per sampler of one job, in the
// order they ran, each with its efficiency against plain sampling's and the
// most efficient one marked; as a table for people, or as a JSON array for
// scripts. Both show the same numbers: the table prints them rounded, the
// JSON in full.
//
// Efficiency is the work a sampler saves for the same error: a run's
// variance falls as 1/t, so sigma^2 t is its cost of precision, and a row's
// efficiency against plain is (sigma_plain^2 t_plain) / (sigma^2 t), with t
// the sampling seconds alone (no kernel build, no warm-up). A vector-valued
// job's row has one efficiency per component, and its figure is their
// median (components whose error is 0, a constant's, have none).
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli/summary.hpp"
#include "strata/job.hpp"

namespace strata {

struct CompareRow {
  Sampler sampler = Sampler::Plain;
  // report.status: "refused" (the sampler cannot run the job, report.why
  // says why) or what the executor said: "ok", "failed", "crashed
  // (SIGSEGV)", "interrupted", "not run", ...
  JobReport report;
  // Filled by rank_rows.
  std::optional<double> efficiency;  // against plain's row (a vector's: the median)
  std::vector<double> efficiencies;  // a vector's per component (NaN where none)
  bool best = false;
};

// What the rows need of the job: its components, and the exact value its
// config gives (one, or one per component).
struct CompareJob {
  int components = 1;
  std::optional<double> exact;
  std::vector<double> exact_components;
};

// Fills each finished row's efficiency against plain's (none when plain did
// not finish, or either sigma or t is 0) and marks the row of the largest
// 1 / (sigma^2 t) when two or more rows have one. Of a vector-valued job,
// the rows' per-component efficiencies and their medians, and the mark on
// the largest median (none without plain's row to measure against).
void rank_rows(std::vector<CompareRow>& rows);

// The table: a row per sampler, the marked row starred, a sampler that did
// not finish shown by what became of it; with `exact`, each estimate's
// error in its sigmas. A vector-valued job's rows give the median
// efficiency and the least and most of a component, and with `exact` the
// largest error of a component in its sigmas.
void print_compare_table(std::ostream& out, const std::vector<CompareRow>& rows,
                         const CompareJob& job);

// An array of one object per row: sampler, status, why, samples, estimate,
// stderr, seconds, efficiency, chi2_dof, reliable, error, error_sigmas,
// best, in that order; numbers as numbers, null where a row has none. A
// vector-valued job's estimate, stderr, error and error_sigmas are arrays
// of one per component, and efficiencies follows efficiency.
nlohmann::ordered_json compare_json(const std::vector<CompareRow>& rows,
                                    const CompareJob& job);

}  // namespace strata
