#pragma once
// What `strata run` and `strata check` do, as library calls the CLI and the
// tests share. All configs are validated and all kernels built before any
// job runs; a refused run writes nothing.
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "strata/config.hpp"

namespace strata {

// Exit statuses.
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
};

int run_command(const RunRequest& req, std::ostream& out, std::ostream& err);
// Validates configs and builds their kernels; runs nothing, writes nothing.
int check_command(const RunRequest& req, std::ostream& out, std::ostream& err);
int devices_command(std::ostream& out, std::ostream& err);

}  // namespace strata
