#pragma once
// Shared by the end-to-end tests: run build/strata as a child process (and
// wait for it, or signal it), and a fixture with a scratch directory.
#include <gtest/gtest.h>
#include <sys/types.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace strata::test {

namespace fs = std::filesystem;

struct Proc {
  int status = -1;  // exit status; 128 + signal if a signal ended it
  std::string out, err;
};

// A job of about a second of sampling, in 9 launches of 2^25 samples (5 for
// a shard of two): long enough to be stopped in the middle.
extern const char* const kLongJob;

// Runs `strata ARGS` to the end.
Proc run_strata(const std::string& args);

// Runs `strata ARGS` to the end in the working directory `cwd`.
Proc run_strata_in(const fs::path& cwd, const std::string& args);

// Runs `strata ARGS --shard i/N --out DIR/part<i>` for i = 0 .. N-1 (a shard
// that fails fails the test), then `strata merge` of their out dirs into
// `merged`; returns the merge.
Proc shard_and_merge(const std::string& args, int shards, const fs::path& dir,
                     const fs::path& merged);

// Starts `strata ARGS` in the background; wait_for() collects it.
struct Child {
  pid_t pid = -1;
  fs::path out, err;
};
Child start_strata(const std::string& args, const fs::path& scratch);
Proc wait_for(const Child& c);
// wait_for with a deadline: a child still running after `seconds` is
// killed, and the test fails instead of hanging.
Proc wait_at_most(const Child& c, double seconds, double* took = nullptr);

// configs/*.toml in name order, but those that hold a render job: the
// render kind runs apart from these tests (an image of 256 samples per
// pixel is no quick end-to-end run, and --samples 1e7 would make it far
// longer), so the shipped integrals are what they run and keep the bits of.
std::vector<fs::path> shipped_integrate_configs();

nlohmann::json read_json(const fs::path& p);
std::string read_text(const fs::path& p);
// A CSV file's rows, split at commas (a trailing comma makes an empty cell).
std::vector<std::vector<std::string>> csv_rows(const fs::path& p);

// The fields that carry the numbers of a result, for bit-for-bit comparisons
// (timings and provenance left out).
nlohmann::json numbers_of(const nlohmann::json& result);

// STRATA_FAULT_BUILD set for as long as this lives: the worker's test hook
// that makes one job's build crash or hang ("<job name>:crash" or ":hang").
struct BuildFault {
  explicit BuildFault(const std::string& spec);
  ~BuildFault();
};

// For as long as this lives, a worker's fault under AddressSanitizer (the
// sanitizer guard) stays a signal for the supervisor to see instead of
// becoming ASan's report.
struct SegvStaysASignal {
  SegvStaysASignal();
  ~SegvStaysASignal();
  std::string saved;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override;
  // A passing test leaves nothing behind; a failing one keeps its files to look at.
  void TearDown() override;
  fs::path write(const std::string& name, const std::string& text);
  std::size_t files_in_out() const;
  fs::path dir, out;
};

}  // namespace strata::test
