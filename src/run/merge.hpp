#pragma once
// Merging partial results of shards into the results an unsharded run would
// have written, bit for bit: the parts of one job (run/parts.hpp) are joined
// with one completeness check and their records replayed in batch order
// into the job kind's reduction.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run/parts.hpp"
#include "strata/result.hpp"

namespace strata {

// What a list of files and directories holds: parts of sharded runs by job
// name, and partial sweeps (file, content); files that could not be read or
// are refused (file, why, with the fix). A part of a run is kept only when
// its checksum holds, its top-level name is its job's and a valid job name,
// its job matches its config hash, and its content is what its shard could
// have written (run/integrity.hpp); a partial sweep only when its checksum
// holds, its plan matches its sweep hash, its name is its job's and a valid
// job name, and each of its parts is what its shard of the plan runs
// (run/sweep.hpp). So the job names here are safe to name files in an out
// dir. A directory's files that are not partial results are left out; a
// named file that is not one is an error.
struct Partials {
  std::map<std::string, std::vector<Part>> runs;
  std::map<std::string, nlohmann::json> run_results;  // by file: the fields beside the part
  std::vector<std::pair<std::string, nlohmann::json>> sweeps;
  std::vector<std::pair<std::string, std::string>> errors;
};
Partials read_partials(const std::vector<std::string>& paths);

// One job's result from its shards' parts, and its result JSON; throws
// std::runtime_error naming what is missing, repeated or foreign.
struct MergedRun {
  Result result;
  nlohmann::json json;
};
MergedRun merge_run(const std::vector<Part>& parts, const Partials& from);

}  // namespace strata
