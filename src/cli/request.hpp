#pragma once
// A request to run configs, as the command line gives it: which, where, on
// what device, with what overrides, how the runs are split and saved, and
// how much to print; and the exit statuses of the commands.
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "cl/program_cache.hpp"
#include "core/shard.hpp"
#include "strata/config.hpp"

namespace strata {

// Exit statuses. An interrupted run exits 128 + the signal (130 for SIGINT).
constexpr int kExitOk = 0;
constexpr int kExitJobFailed = 1;
constexpr int kExitUsage = 2;

struct RunRequest {
  std::vector<std::string> configs;
  std::filesystem::path out_dir = "results";
  std::string device;  // see Device::open
  Overrides overrides;
  bool quiet = false;
  bool progress = false;  // draw a progress bar on stderr
  std::size_t work_group_size = 0;
  std::filesystem::path cache_dir = "<default>";  // "" disables the disk cache
  // Run the valid jobs when some configs are bad (exit 1 instead of 2).
  bool keep_going = false;
  // Ignore (and replace) checkpoints instead of resuming from them.
  bool restart = false;
  // Seconds between checkpoints of a running job; 0: only when interrupted.
  double checkpoint_interval = 5;
  std::optional<Shard> shard;
  // Seconds any job may run (replaces the configs' time_limit).
  std::optional<double> time_limit;
  // Build and run the jobs in a worker process, so that a kernel that
  // crashes or hangs takes down only its own job (--no-isolation: in this
  // process, for debugging).
  bool isolate = true;
};

// The program cache a request names (its cache_dir, or the user's default).
ProgramCache program_cache_for(const RunRequest& req);
// Creates `dir` and checks a file can be written there (through a file of a
// name of its own, so no file of the user's is touched); false (and why, on
// err) if not.
bool ensure_out_dir(const std::filesystem::path& dir, std::ostream& err);

}  // namespace strata
