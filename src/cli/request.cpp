#include "cli/request.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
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
    std::string probe = (dir / ".strata-write-test-XXXXXX").string();
    const int fd = ::mkstemp(probe.data());
    if (fd < 0) throw std::runtime_error(std::strerror(errno));
    ::close(fd);
    ::unlink(probe.c_str());
    return true;
  } catch (const std::exception& e) {
    err << "error: cannot write results to " << dir.string() << ": " << e.what()
        << "; nothing was run\n";
    return false;
  }
}

}  // namespace strata
