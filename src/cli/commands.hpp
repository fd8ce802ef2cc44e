#pragma once
// The commands of the strata executable: each prints what it did and
// returns its exit status. All configs are validated and all kernels built
// before any job runs; a refused run writes nothing.
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "run/request.hpp"
#include "run/sweep.hpp"

namespace strata {

int run_command(const RunRequest& req, std::ostream& out, std::ostream& err);
// Validates configs and builds their kernels; runs nothing, writes nothing.
int check_command(const RunRequest& req, std::ostream& out, std::ostream& err);
int devices_command(std::ostream& out, std::ostream& err);

struct MergeRequest {
  std::vector<std::string> parts;  // partial result files, or directories of them
  std::filesystem::path out_dir = "results";
  bool quiet = false;
};
// Partial results of shards into the results an unsharded run would have
// written. Exit 0 when every job merged, 2 when the parts are inconsistent
// (nothing is written for that job), naming what is missing or overlapping.
int merge_command(const MergeRequest& req, std::ostream& out, std::ostream& err);

}  // namespace strata
