// Golden bits: the exact estimate and stderr of every integral in configs/ and of
// the golden battery (tests/golden/battery.toml), run whole, sharded and
// merged, resumed after a kill, and swept, checked against
// tests/golden/bits.json. A change that moves a bit of any result fails
// here; one that must (say which and why) re-records the file in its own
// commit with
//   STRATA_UPDATE_GOLDEN=1 ctest --test-dir build -R Golden
// The bits belong to the device that recorded them (a vector build's lane
// sums, the driver's exp): on another device the test still checks that
// every path to a result gives the bits of the whole run, and says that it
// compared nothing against the file.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <thread>

#include "cli_support.hpp"
#include "core/exact_json.hpp"

namespace {

using namespace strata::test;

const fs::path kSource = STRATA_SOURCE_DIR;
const fs::path kGolden = kSource / "tests" / "golden" / "bits.json";

// A number's bits; a vector's, each component's in turn.
std::string bits_of(const nlohmann::json& v) {
  if (v.is_array()) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ",") + bits_of(x);
    return s;
  }
  return v.is_number() ? strata::double_bits(v.get<double>()) : "null";
}

class Golden : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    update_ = std::getenv("STRATA_UPDATE_GOLDEN") != nullptr;
    Proc d = run_strata("devices");
    ASSERT_EQ(d.status, 0) << d.err;
    device_ = d.out.substr(0, d.out.find('\n'));
    std::ifstream in(kGolden);
    if (in) file_ = nlohmann::json::parse(in);
    compare_ = !update_ && file_.value("device", "") == device_;
    if (!update_ && !compare_)
      std::printf(
          "note: %s was recorded on '%s', not on this device ('%s'): only the paths to "
          "each result are compared with one another\n",
          kGolden.c_str(), file_.value("device", "").c_str(), device_.c_str());
  }

  // One observation of a result's bits under `key`: against the file (or,
  // off its device, against the first observation of that key).
  void observe(const std::string& key, const nlohmann::json& estimate,
               const nlohmann::json& standard_error, const std::string& how) {
    const nlohmann::json got = {{"estimate", bits_of(estimate)},
                                {"stderr", bits_of(standard_error)}};
    auto [it, fresh] = seen_.emplace(key, got);
    if (!fresh) EXPECT_EQ(it->second, got) << key << " by " << how << " differs from its first run";
    if (compare_) {
      ASSERT_TRUE(file_["results"].contains(key)) << key << " is not in " << kGolden;
      EXPECT_EQ(file_["results"][key], got) << key << " by " << how;
    }
  }

  void observe_results(const std::string& prefix, const fs::path& out_dir, const std::string& how,
                       const std::vector<std::string>& only = {}) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(out_dir)) {
      if (e.path().extension() != ".json") continue;
      const auto r = read_json(e.path());
      if (r.value("partial", false) || !r.contains("estimate")) continue;
      const std::string name = r["name"];
      if (!only.empty() && std::find(only.begin(), only.end(), name) == only.end()) continue;
      observe(prefix + name, r["estimate"], r["stderr"], how);
      // A grid's points, each under its index.
      if (r.contains("grid")) {
        const auto g = read_json(out_dir / r["grid"]["json"].get<std::string>());
        for (std::size_t p = 0; p < g["points"].size(); ++p)
          observe(prefix + name + "/" + std::to_string(p), g["points"][p]["estimate"],
                  g["points"][p]["stderr"], how);
      }
      ++n;
    }
    EXPECT_GT(n, 0) << "no results in " << out_dir;
  }

  void observe_sweep(const std::string& name, const fs::path& file, const std::string& how) {
    const auto s = read_json(file);
    ASSERT_TRUE(s.contains("points")) << file;
    for (const auto& p : s["points"])
      observe("sweep/" + name + "/" + p["sampler"].get<std::string>() + "/" +
                  std::to_string(p["samples"].get<std::uint64_t>()),
              p["estimate"], p["stderr"], how);
  }

  void TearDown() override {
    Cli::TearDown();
    if (!update_ || HasFailure()) return;
    // Each test adds its own keys to what is on file.
    nlohmann::json f = file_;
    f["device"] = device_;
    for (const auto& [k, v] : seen_) f["results"][k] = v;
    std::ofstream(kGolden) << f.dump(1) << "\n";
    std::printf("recorded %zu results in %s\n", seen_.size(), kGolden.c_str());
  }

  bool update_ = false, compare_ = false;
  std::string device_;
  nlohmann::json file_ = nlohmann::json::object();
  std::map<std::string, nlohmann::json> seen_;
};

TEST_F(Golden, ShippedConfigsKeepTheirBits) {
  std::string configs;
  for (const fs::path& f : shipped_integrate_configs()) configs += f.string() + " ";
  Proc r = run_strata("run " + configs + "-q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  observe_results("configs/", out, "run");
}

TEST_F(Golden, BatteryKeepsItsBitsWholeShardedAndMerged) {
  const std::string battery = (kSource / "tests" / "golden" / "battery.toml").string();
  Proc r = run_strata("run " + battery + " -q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  observe_results("battery/", out, "run");

  // Three shards of the jobs that shard (every one but vegas and the target
  // error), merged: a plain job with a short last batch among them.
  std::ifstream in(battery);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string kept;
  for (std::size_t at = text.find("[[job]]"); at != std::string::npos;) {
    const std::size_t next = text.find("[[job]]", at + 1);
    const std::string job = text.substr(at, next == std::string::npos ? next : next - at);
    if (job.find("\"vegas\"") == std::string::npos && job.find("target_") == std::string::npos)
      kept += job;
    at = next;
  }
  const std::string cfg = write("shardable.toml", kept).string();
  std::string parts;
  for (int i = 0; i < 3; ++i) {
    const fs::path d = dir / ("part" + std::to_string(i));
    Proc s =
        run_strata("run " + cfg + " -q --shard " + std::to_string(i) + "/3 --out " + d.string());
    ASSERT_EQ(s.status, 0) << s.err;
    parts += d.string() + " ";
  }
  Proc m = run_strata("merge " + parts + "-q --out " + (dir / "merged").string());
  ASSERT_EQ(m.status, 0) << m.err;
  observe_results("battery/", dir / "merged", "3 shards merged");
}

TEST_F(Golden, ResumedRunKeepsTheBitsOfAWholeOne) {
  const fs::path cfg = write("long.toml", kLongJob);
  Proc whole = run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string());
  ASSERT_EQ(whole.status, 0) << whole.err;
  observe_results("resume/", dir / "whole", "run");

  // Killed outright after its first checkpoint, then run again: it resumes.
  Child c = start_strata(
      "run " + cfg.string() + " -q --checkpoint-every 0.01 --out " + out.string(), dir);
  const fs::path ck = out / "long.checkpoint.json";
  for (int i = 0; i < 3000 && !fs::exists(ck); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(fs::exists(ck)) << "no checkpoint appeared";
  ::kill(c.pid, SIGKILL);
  wait_for(c);
  Proc again = run_strata("run " + cfg.string() + " -q --out " + out.string());
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_GE(read_json(out / "long.json")["resumes"].get<int>(), 1);
  observe_results("resume/", out, "a resumed run");
}

TEST_F(Golden, SweepKeepsItsBitsWholeAndSharded) {
  const std::string cfg = (kSource / "configs" / "convergence.toml").string();
  Proc s = run_strata("sweep " + cfg + " -q --samples 1e3:1e7:x10 --sampler " +
                      "plain,stratified,latin,sobol --out " + out.string());
  ASSERT_EQ(s.status, 0) << s.err;
  observe_sweep("smooth-2d", out / "smooth-2d.sweep.json", "sweep");
  Proc v = run_strata("sweep " + cfg + " -q --samples 1e4:1e6:x10 --sampler vegas --out " +
                      (dir / "vegas").string());
  ASSERT_EQ(v.status, 0) << v.err;
  observe_sweep("smooth-2d", dir / "vegas" / "smooth-2d.sweep.json", "sweep");

  std::string parts;
  for (int i = 0; i < 2; ++i) {
    const fs::path d = dir / ("part" + std::to_string(i));
    Proc p = run_strata("sweep " + cfg + " -q --samples 1e3:1e7:x10 --sampler " +
                        "plain,stratified,latin,sobol --shard " + std::to_string(i) + "/2 --out " +
                        d.string());
    ASSERT_EQ(p.status, 0) << p.err;
    parts += d.string() + " ";
  }
  Proc m = run_strata("merge " + parts + "-q --out " + (dir / "merged").string());
  ASSERT_EQ(m.status, 0) << m.err;
  observe_sweep("smooth-2d", dir / "merged" / "smooth-2d.sweep.json", "2 shards merged");
}

}  // namespace
