#include "cli_support.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "strata/config.hpp"

namespace strata::test {

const char* const kLongJob = R"toml([[job]]
name = "long"
dims = 3
integrand = "x[0] * x[1] + sin(x[2])"
samples = 3e8
sampler = "stratified"
precision = "single"
)toml";

namespace {
int decode(int rc) {
  if (WIFEXITED(rc)) return WEXITSTATUS(rc);
  if (WIFSIGNALED(rc)) return 128 + WTERMSIG(rc);
  return -1;
}
}  // namespace

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<fs::path> shipped_integrate_configs() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(STRATA_SOURCE_DIR) / "configs")) {
    if (e.path().extension() != ".toml") continue;
    std::vector<ConfigIssue> issues;
    const auto jobs = parse_config(read_text(e.path()), e.path().string(), Overrides{}, issues);
    // A config with problems stays in, for the tests that run it to show them.
    if (std::none_of(jobs.begin(), jobs.end(), [](const Job& j) { return j.is_render(); }))
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::vector<std::vector<std::string>> csv_rows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(read_text(p));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

nlohmann::json numbers_of(const nlohmann::json& r) {
  nlohmann::json n;
  for (const char* k : {"estimate", "stderr", "variance", "ci95", "ci95_factor", "used",
                        "nonfinite", "batches", "samples", "batch", "config_hash"})
    if (r.contains(k)) n[k] = r[k];
  return n;
}

Proc run_strata(const std::string& args) { return run_strata_in("", args); }

Proc shard_and_merge(const std::string& args, int shards, const fs::path& dir,
                     const fs::path& merged) {
  std::string parts;
  for (int i = 0; i < shards; ++i) {
    const fs::path d = dir / ("part" + std::to_string(i));
    const Proc sh = run_strata(args + " --shard " + std::to_string(i) + "/" +
                               std::to_string(shards) + " --out " + d.string());
    EXPECT_EQ(sh.status, 0) << "shard " << i << ": " << sh.err;
    parts += d.string() + " ";
  }
  return run_strata("merge " + parts + "--out " + merged.string());
}

Proc run_strata_in(const fs::path& cwd, const std::string& args) {
  // Per process: ctest runs tests in parallel.
  const fs::path tmp =
      fs::path(::testing::TempDir()) / ("strata_cli_io_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const std::string o = (tmp / "out.txt").string(), e = (tmp / "err.txt").string();
  const std::string cd = cwd.empty() ? "" : "cd '" + cwd.string() + "' && ";
  const std::string cmd = cd + std::string(STRATA_BINARY) + " " + args + " >" + o + " 2>" + e;
  Proc r;
  r.status = decode(std::system(cmd.c_str()));
  r.out = read_text(o);
  r.err = read_text(e);
  return r;
}

Child start_strata(const std::string& args, const fs::path& scratch) {
  Child c;
  c.out = scratch / "child.out";
  c.err = scratch / "child.err";
  const std::string cmd = "exec " + std::string(STRATA_BINARY) + " " + args + " >" +
                          c.out.string() + " 2>" + c.err.string();
  c.pid = ::fork();
  if (c.pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return c;
}

Proc wait_for(const Child& c) {
  int rc = 0;
  ::waitpid(c.pid, &rc, 0);
  Proc r;
  r.status = decode(rc);
  r.out = read_text(c.out);
  r.err = read_text(c.err);
  return r;
}

Proc wait_at_most(const Child& c, double seconds, double* took) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  int rc = 0;
  while (::waitpid(c.pid, &rc, WNOHANG) == 0) {
    if (Clock::now() - t0 > std::chrono::duration<double>(seconds)) {
      ::kill(c.pid, SIGKILL);
      ADD_FAILURE() << "strata still running after " << seconds << " s";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::waitpid(c.pid, &rc, 0);
  if (took) *took = std::chrono::duration<double>(Clock::now() - t0).count();
  Proc p;
  p.status = decode(rc);
  p.out = read_text(c.out);
  p.err = read_text(c.err);
  return p;
}

BuildFault::BuildFault(const std::string& spec) { ::setenv("STRATA_FAULT_BUILD", spec.c_str(), 1); }
BuildFault::~BuildFault() { ::unsetenv("STRATA_FAULT_BUILD"); }

SegvStaysASignal::SegvStaysASignal() {
  if (const char* asan = std::getenv("ASAN_OPTIONS")) {
    saved = asan;
    ::setenv("ASAN_OPTIONS", (saved + ":handle_segv=0").c_str(), 1);
  }
}
SegvStaysASignal::~SegvStaysASignal() {
  if (!saved.empty()) ::setenv("ASAN_OPTIONS", saved.c_str(), 1);
}

void Cli::SetUp() {
  // Per process too: two builds' suites may run the same test at once.
  dir = fs::path(::testing::TempDir()) /
        ("strata_cli_" +
         std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
         std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  out = dir / "out";
}

void Cli::TearDown() {
  std::error_code ec;
  if (!HasFailure()) fs::remove_all(dir, ec);
}

fs::path Cli::write(const std::string& name, const std::string& text) {
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

std::size_t Cli::files_in_out() const {
  if (!fs::exists(out)) return 0;
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(out), fs::directory_iterator{}));
}

}  // namespace strata::test
