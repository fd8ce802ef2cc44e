#pragma once
// The one place programs are built. A program is looked up by a key made of
// its source, build options and the device's identity (name, versions,
// driver): first in memory, then on disk under $STRATA_CACHE_DIR,
// $XDG_CACHE_HOME/strata or ~/.cache/strata, and only then compiled. Failed
// builds are remembered too, so a variant that does not compile (the vector
// build of a scalar-only integrand) costs its compile once, not every run.
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "cl/device.hpp"

namespace strata {

struct CacheStats {
  int memory_hits = 0;
  int disk_hits = 0;
  int compiles = 0;  // programs compiled from source (successful or not)
};

class ProgramCache {
 public:
  // dir empty: no disk cache (memory only).
  explicit ProgramCache(std::filesystem::path dir = default_dir());
  static std::filesystem::path default_dir();

  // Builds or fetches; on a compile failure returns nullopt and sets *log.
  std::optional<cl::Program> try_build(Device& device, const std::string& source,
                                       const std::string& options, std::string* log);
  // Same, but throws BuildError with the log.
  cl::Program build(Device& device, const std::string& source, const std::string& options);

  const CacheStats& stats() const { return stats_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  struct Entry {
    std::optional<cl::Program> program;
    std::string log;
  };
  std::filesystem::path dir_;
  std::map<std::string, Entry> memory_;  // full key -> entry
  CacheStats stats_;
  bool warned_ = false;
  void warn(const std::string& what);
};

}  // namespace strata
