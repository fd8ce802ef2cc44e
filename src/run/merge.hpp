#pragma once
// `strata merge`: partial results of shards into the results an unsharded run
// would have written, bit for bit. Partials of one job must share its config
// hash and shard count; together they must cover its batches exactly once.
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace strata {

struct MergeRequest {
  std::vector<std::string> parts;  // partial result files, or directories of them
  std::filesystem::path out_dir = "results";
  bool quiet = false;
};

// Exit 0 when every job merged, 2 when the parts are inconsistent (nothing is
// written for that job), naming what is missing or overlapping.
int merge_command(const MergeRequest& req, std::ostream& out, std::ostream& err);

}  // namespace strata
