#include "cli/request.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ostream>

namespace strata {

namespace fs = std::filesystem;

ProgramCache program_cache_for(const RunRequest& req) {
  if (req.cache_dir == "<default>") return ProgramCache(ProgramCache::default_dir());
  return ProgramCache(req.cache_dir);
}

bool ensure_out_dir(const fs::path& dir, std::ostream& err) {
  try {
    fs::create_directories(dir);
    const auto probe = dir / ".strata-write-test";
    std::FILE* f = std::fopen(probe.c_str(), "w");
    if (!f) throw std::runtime_error(std::strerror(errno));
    std::fclose(f);
    fs::remove(probe);
    return true;
  } catch (const std::exception& e) {
    err << "error: cannot write results to " << dir.string() << ": " << e.what()
        << "; nothing was run\n";
    return false;
  }
}

}  // namespace strata
