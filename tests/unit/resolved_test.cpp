// A job's resolved() description is all that partial results carry to
// `strata merge`: job_from_resolved must give back a job with the same
// description and hash, for every shipped config and the golden battery,
// under every sampler. Parsing only; no device.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "strata/config.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

// configs/*.toml in name order, then the golden battery.
std::vector<fs::path> config_files() {
  const fs::path source = STRATA_SOURCE_DIR;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(source / "configs"))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  files.push_back(source / "tests" / "golden" / "battery.toml");
  return files;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The jobs of every file under `ov`, with the problems of the ones that are
// not valid under it.
std::vector<Job> all_jobs(const Overrides& ov, std::vector<ConfigIssue>& issues) {
  std::vector<Job> jobs;
  for (const auto& f : config_files()) {
    auto parsed = parse_config(read_file(f), f.string(), ov, issues);
    jobs.insert(jobs.end(), parsed.begin(), parsed.end());
  }
  return jobs;
}

// Both straight from the JSON and through its text, as a partial result
// file holds it.
void expect_round_trip(const Job& job) {
  SCOPED_TRACE(job.file + ": " + job.name);
  const nlohmann::json r = job.resolved();
  for (const Job& back :
       {job_from_resolved(r), job_from_resolved(nlohmann::json::parse(r.dump()))}) {
    EXPECT_EQ(back.resolved(), r) << back.resolved().dump() << "\n" << r.dump();
    EXPECT_EQ(back.hash(), job.hash());
  }
}

TEST(Resolved, ShippedConfigsAndTheBatteryRoundTrip) {
  std::vector<ConfigIssue> issues;
  const auto jobs = all_jobs(Overrides{}, issues);
  ASSERT_TRUE(issues.empty()) << issues[0].str();
  ASSERT_GE(jobs.size(), 30u);  // 15 in configs/, 18 in the battery
  for (const Job& j : jobs) expect_round_trip(j);
}

// Each sampler set from the command line; the jobs that sampler cannot run
// (too few batches, an importance method vegas refuses) are left out.
TEST(Resolved, EverySamplerByOverrideRoundTrips) {
  for (const auto& name : sampler_names()) {
    SCOPED_TRACE(name);
    Overrides ov;
    ov.sampler = sampler_from_string(name);
    std::vector<ConfigIssue> issues;
    const auto jobs = all_jobs(ov, issues);
    ASSERT_GE(jobs.size(), 20u);
    for (const Job& j : jobs) {
      EXPECT_EQ(j.sampler, *ov.sampler);
      expect_round_trip(j);
    }
  }
}

TEST(Resolved, VegasJobWithEveryKeyRoundTrips) {
  std::vector<ConfigIssue> issues;
  const auto jobs = parse_config(R"([[job]]
name = "v"
dims = 3
lower = -1
upper = [1, 2, 3]
integrand = "A * x[0] * x[1] + x[2]"
params = { A = 2, B = 0.5 }
samples = 1_000_000
sampler = "vegas"
precision = "single"
seed = 9
exact = 3.25
iterations = 7
warmup = 3
warmup_fraction = 0.2
bins = 40
alpha = 1.5
beta = 0.5
points = "random"
importance = { method = "inverse_cdf", pdf = "1", inverse_cdf = "u" }
)",
                                 "vegas.toml", Overrides{}, issues);
  ASSERT_TRUE(issues.empty()) << issues[0].str();
  ASSERT_EQ(jobs.size(), 1u);
  const Job& j = jobs[0];
  ASSERT_EQ(j.sampler, Sampler::Vegas);
  ASSERT_TRUE(j.resolved().contains("vegas"));
  expect_round_trip(j);
  const Job back = job_from_resolved(j.resolved());
  EXPECT_EQ(back.integral().vegas.iterations, 7);
  EXPECT_EQ(back.integral().vegas.warmup, 3);
  EXPECT_EQ(back.integral().vegas.warmup_fraction, 0.2);
  EXPECT_EQ(back.integral().vegas.warmup_samples, j.integral().vegas.warmup_samples);
  EXPECT_EQ(back.integral().vegas.bins, 40);
  EXPECT_EQ(back.integral().vegas.alpha, 1.5);
  EXPECT_EQ(back.integral().vegas.beta, 0.5);
  EXPECT_EQ(back.integral().vegas.points, VegasPoints::Random);
  EXPECT_EQ(back.integral().vegas.probe_samples, 0u);
  EXPECT_EQ(back.batch, j.batch);
  EXPECT_EQ(back.samples, j.samples);
}

}  // namespace
}  // namespace strata
