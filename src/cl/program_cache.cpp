#include "cl/program_cache.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "strata/error.hpp"
#include "core/hash.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;
constexpr const char* kMagic = "strata-program-cache-1\n";

// Entry file: magic, key length, key, status ("ok"/"fail"), payload length,
// payload (the device binary, or the build log of a failure). The full key is
// stored and compared, so a hash collision is a miss, never a wrong program.
std::string encode(const std::string& key, bool ok, const std::string& payload) {
  std::string s = kMagic;
  s += std::to_string(key.size()) + "\n" + key;
  s += ok ? "ok\n" : "fail\n";
  s += std::to_string(payload.size()) + "\n" + payload;
  return s;
}

bool decode(const std::string& data, const std::string& key, bool* ok, std::string* payload) {
  std::istringstream in(data);
  std::string magic(std::string(kMagic).size(), '\0');
  in.read(magic.data(), static_cast<std::streamsize>(magic.size()));
  if (magic != kMagic) return false;
  std::size_t n = 0;
  if (!(in >> n) || in.get() != '\n' || n > data.size()) return false;
  std::string k(n, '\0');
  in.read(k.data(), static_cast<std::streamsize>(n));
  if (!in || k != key) return false;
  std::string status;
  if (!std::getline(in, status)) return false;
  if (status != "ok" && status != "fail") return false;
  *ok = status == "ok";
  if (!(in >> n) || in.get() != '\n' || n > data.size()) return false;
  payload->assign(n, '\0');
  in.read(payload->data(), static_cast<std::streamsize>(n));
  return static_cast<bool>(in);
}

std::string build_log(const cl::Program& p, const cl::Device& d) {
  try {
    return p.getBuildInfo<CL_PROGRAM_BUILD_LOG>(d);
  } catch (const cl::Error&) {
    return "";
  }
}

class StderrSilencer {
 public:
  StderrSilencer() {
    std::fflush(stderr);
    saved_ = ::dup(STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    if (null >= 0) ::close(null);
  }
  ~StderrSilencer() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }

 private:
  int saved_ = -1;
};

}  // namespace

ProgramCache::ProgramCache(fs::path dir) : dir_(std::move(dir)) {}

fs::path ProgramCache::default_dir() {
  if (const char* d = std::getenv("STRATA_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return fs::path(x) / "strata";
  if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".cache" / "strata";
  return {};
}

void ProgramCache::warn(const std::string& what) {
  if (warned_) return;
  warned_ = true;
  std::cerr << "strata: warning: program cache " << dir_ << " unusable (" << what
            << "); kernels will be compiled every run\n";
}

std::optional<cl::Program> ProgramCache::try_build(Device& device, const std::string& source,
                                                   const std::string& options, std::string* log) {
  const std::string key = device.identity() + "\n" + options + "\n" + source;
  if (auto it = memory_.find(key); it != memory_.end()) {
    ++stats_.memory_hits;
    if (log) *log = it->second.log;
    return it->second.program;
  }
  const std::string name = hex64(fnv1a64(key));
  const fs::path file = dir_.empty() ? fs::path{} : dir_ / (name + ".bin");
  const std::vector<cl::Device> devs{device.device()};

  // Disk.
  if (!file.empty()) {
    std::ifstream in(file, std::ios::binary);
    if (in) {
      std::stringstream ss;
      ss << in.rdbuf();
      bool ok = false;
      std::string payload;
      if (decode(ss.str(), key, &ok, &payload)) {
        if (!ok) {
          ++stats_.disk_hits;
          memory_[key] = {std::nullopt, payload};
          if (log) *log = payload;
          return std::nullopt;
        }
        try {
          cl::Program::Binaries bins{std::vector<unsigned char>(payload.begin(), payload.end())};
          cl::Program p(device.context(), devs, bins);
          p.build(devs, options.c_str());
          ++stats_.disk_hits;
          memory_[key] = {p, ""};
          return p;
        } catch (const cl::Error&) {
          // A stale or foreign binary: fall through and compile afresh.
        }
      }
    }
  }

  // Compile.
  ++stats_.compiles;
  cl::Program p;
  try {
    p = cl::Program(device.context(), source);
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
  bool ok = true;
  bool cacheable = true;  // only a genuine compile error is remembered
  std::string text;
  try {
    // Some drivers (PoCL among them) also print compiler diagnostics to
    // stderr; the log is reported through BuildError instead, and a failed
    // vector attempt is expected, so keep stderr quiet while compiling.
    StderrSilencer quiet;
    p.build(devs, options.c_str());
  } catch (const cl::BuildError& e) {
    ok = false;
    for (const auto& [d, l] : e.getBuildLog()) text += l;
  } catch (const cl::Error& e) {
    if (e.err() != CL_BUILD_PROGRAM_FAILURE && e.err() != CL_INVALID_BUILD_OPTIONS)
      throw ClError(e.what(), e.err());
    ok = false;
    cacheable = e.err() == CL_BUILD_PROGRAM_FAILURE;
    text = build_log(p, device.device());
  }
  std::string payload = text;
  if (ok) {
    try {
      auto bins = p.getInfo<CL_PROGRAM_BINARIES>();
      payload.assign(bins.at(0).begin(), bins.at(0).end());
    } catch (const cl::Error& e) {
      throw ClError(e.what(), e.err());
    }
  }
  if (!file.empty() && cacheable) {
    try {
      write_file_atomic(file, encode(key, ok, payload));
    } catch (const std::exception& e) {
      warn(e.what());
    }
  }
  if (!ok) {
    memory_[key] = {std::nullopt, text};
    if (log) *log = text;
    return std::nullopt;
  }
  memory_[key] = {p, ""};
  return p;
}

cl::Program ProgramCache::build(Device& device, const std::string& source,
                                const std::string& options) {
  std::string log;
  auto p = try_build(device, source, options, &log);
  if (!p) throw BuildError("kernel build failed", log);
  return *p;
}

}  // namespace strata
