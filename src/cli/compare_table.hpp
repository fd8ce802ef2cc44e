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
// the sampling seconds alone (no kernel build, no warm-up).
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
  std::optional<double> efficiency;  // against plain's row
  bool best = false;
};

// Fills each finished row's efficiency against plain's (none when plain did
// not finish, or either sigma or t is 0) and marks the row of the largest
// 1 / (sigma^2 t) when two or more rows have one.
void rank_rows(std::vector<CompareRow>& rows);

// The table: a row per sampler, the marked row starred, a sampler that did
// not finish shown by what became of it; with `exact`, each estimate's
// error in its sigmas.
void print_compare_table(std::ostream& out, const std::vector<CompareRow>& rows,
                         std::optional<double> exact);

// An array of one object per row: sampler, status, why, samples, estimate,
// stderr, seconds, efficiency, chi2_dof, reliable, error, error_sigmas,
// best, in that order; numbers as numbers, null where a row has none.
nlohmann::ordered_json compare_json(const std::vector<CompareRow>& rows,
                                    std::optional<double> exact);

}  // namespace strata
