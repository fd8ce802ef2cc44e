// The fuzz target of config reading. One input is the text of one TOML
// config; it is read and validated as `strata check` reads it (read_configs
// on a file: parse, every type's keys, resolve, unique names), stopping
// before any device or kernel build, and each valid job's resolved form is
// hashed and read back as a partial result's would be.
//
// A bad config is reported as issues, which is fine. Everything else is a
// bug: an exception out of read_configs (it throws nothing for a bad
// config), a resolved job that does not read back to the same hash (merge
// would refuse its parts), a crash, undefined behaviour, a leak or a hang.
//
// The same entry point is built without libFuzzer by replay_main.cpp, which
// feeds it the kept crash inputs in regressions/ as an ordinary test.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "strata/config.hpp"
#include "strata/job.hpp"

namespace {

namespace fs = std::filesystem;

// The file each input is written to: read_configs reads files, and paths in
// a config (a scene file, a mesh) are taken from its folder, where the
// fixtures (a scene file, an OBJ mesh) lie for an input to name. One folder
// per process, so that parallel fuzzing processes do not share it; it goes
// when the process exits normally, and a crash leaves it with its input.
struct InputFolder {
  fs::path dir = fs::temp_directory_path() / ("strata-fuzz-" + std::to_string(getpid()));
  InputFolder() {
    fs::create_directories(dir);
    for (const auto& e : fs::directory_iterator(STRATA_FUZZ_FIXTURES))
      fs::copy_file(e.path(), dir / e.path().filename(), fs::copy_options::overwrite_existing);
  }
  ~InputFolder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const fs::path& input_path() {
  static const InputFolder folder;
  static const fs::path p = folder.dir / "config.toml";
  return p;
}

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "config fuzz: %s\n", what.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path& path = input_path();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) fail("cannot write " + path.string());
  }
  const strata::LoadedConfigs lc = strata::read_configs({path.string()}, {});
  for (const strata::ConfigIssue& i : lc.issues) (void)i.str();
  for (const strata::Job& job : lc.jobs) {
    const std::string hash = job.hash();
    if (strata::job_from_resolved(job.resolved()).hash() != hash)
      fail("job '" + job.name + "' does not read back from its resolved form to hash " + hash);
  }
  return 0;
}
