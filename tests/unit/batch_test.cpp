// Reading a batch of configs: the valid jobs and every problem of all the
// files, found before anything runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "strata/config.hpp"

namespace {

namespace fs = std::filesystem;

std::string job(const std::string& name, const std::string& integrand,
                const std::string& extra = "") {
  return "[[job]]\nname = \"" + name + "\"\ndims = 2\nintegrand = \"" + integrand +
         "\"\nsamples = 100000\n" + extra;
}

TEST(ReadConfigs, ReturnsTheValidJobsAndEveryProblem) {
  const fs::path d = fs::path(::testing::TempDir()) / "strata_read_configs";
  fs::create_directories(d);
  std::ofstream(d / "a.toml") << job("a", "x[0]") << job("dup", "1.0");
  std::ofstream(d / "b.toml") << job("dup", "2.0") << "[[job]]\nname = \"bad\"\ndims = 0\n";
  const auto c = strata::read_configs({(d / "a.toml").string(), (d / "b.toml").string()}, {});
  ASSERT_EQ(c.jobs.size(), 2u);
  EXPECT_EQ(c.jobs[0].name, "a");
  EXPECT_EQ(c.jobs[1].name, "dup");
  EXPECT_EQ(c.jobs[1].integral().integrand, "1.0") << "the first use of a name is the valid one";
  ASSERT_GE(c.issues.size(), 3u);  // the repeated name, dims, and the missing keys
  bool dup = false;
  for (const auto& i : c.issues) dup = dup || i.reason.find("also used at") != std::string::npos;
  EXPECT_TRUE(dup);
  EXPECT_THROW(strata::load_configs({(d / "b.toml").string()}, {}), strata::ConfigError);
}

}  // namespace
