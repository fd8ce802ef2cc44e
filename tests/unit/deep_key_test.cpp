// Keys of too many dotted parts are refused before toml++ parses the text
// (its parser recurses once per part and overflowed the stack on a key of
// tens of thousands), in a config and in a scene file alike; dots in
// strings, comments and values are not counted.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "config/toml_util.hpp"
#include "config_support.hpp"
#include "strata/config.hpp"

namespace strata {
namespace {

std::string parts(int n) {
  std::string k = "a";
  for (int i = 1; i < n; ++i) k += ".a";
  return k;
}

std::vector<ConfigIssue> issues_of(const std::string& text, const std::string& file = "t.toml") {
  std::vector<ConfigIssue> issues;
  parse_config(text, file, {}, issues);
  return issues;
}

TEST(DeepKey, CountsTheDotsOfKeysAndHeaders) {
  using cfg::kMaxKeyParts;
  using cfg::line_of_deep_key;
  EXPECT_EQ(line_of_deep_key(parts(kMaxKeyParts) + " = 1\n"), 0);
  EXPECT_EQ(line_of_deep_key("x = 1\n" + parts(kMaxKeyParts + 1) + " = 1\n"), 2);
  EXPECT_EQ(line_of_deep_key("[" + parts(kMaxKeyParts + 1) + "]\n"), 1);
  EXPECT_EQ(line_of_deep_key("[[" + parts(kMaxKeyParts + 1) + "]]\n"), 1);
  EXPECT_EQ(line_of_deep_key("t = { " + parts(kMaxKeyParts + 1) + " = 1 }\n"), 1);
  // Quoted parts count as parts, the dots inside them do not.
  EXPECT_EQ(line_of_deep_key("a.\"b.c.d\"." + parts(kMaxKeyParts - 1) + " = 1\n"), 1);
  EXPECT_EQ(line_of_deep_key("a.\"" + parts(200) + "\" = 1\n"), 0);
}

TEST(DeepKey, LeavesDotsInStringsCommentsAndValuesAlone) {
  using cfg::line_of_deep_key;
  const std::string many = parts(300);
  EXPECT_EQ(line_of_deep_key("x = \"" + many + "\"\n"), 0);
  EXPECT_EQ(line_of_deep_key("x = '" + many + "'\n"), 0);
  EXPECT_EQ(line_of_deep_key("x = \"\"\"\n" + many + "\n" + many + "\"\"\"\n"), 0);
  EXPECT_EQ(line_of_deep_key("x = '''\n" + many + "'''\n"), 0);
  EXPECT_EQ(line_of_deep_key("x = \"\\\"" + many + "\"\n"), 0) << "an escaped quote";
  EXPECT_EQ(line_of_deep_key("x = \"\"\"a\"\"\"\"\"\n" + parts(10) + " = 1\n"), 0)
      << "quotes of its own before the closing three";
  EXPECT_EQ(line_of_deep_key("# " + many + "\nx = 1\n"), 0);
  std::string floats = "x = [";
  for (int i = 0; i < 300; ++i) floats += "0.5, ";
  EXPECT_EQ(line_of_deep_key(floats + "1.5]\n"), 0);
  // A string that ends lets the dots after it count again, on its line.
  EXPECT_EQ(line_of_deep_key("x = \"\"\"" + many + "\"\"\"\n" + parts(70) + " = 1\n"), 2);
}

TEST(DeepKey, AConfigWithOneIsRefusedByLine) {
  const auto issues = issues_of("[[job]]\nname = \"a\"\nx." + parts(100000) + " = 1\n");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].file, "t.toml");
  EXPECT_EQ(issues[0].line, 3);
  EXPECT_NE(issues[0].reason.find("more than 64 dotted parts"), std::string::npos)
      << issues[0].reason;
}

TEST(DeepKey, AnIntegrandOfManyFloatsIsNoKey) {
  std::string sum = "1.5";
  for (int i = 0; i < 200; ++i) sum += " + 0.25 * x[0]";
  const Job job = test::job_from_toml("[[job]]\nname = \"a\"\ndims = 1\nsamples = 100\n"
                                      "integrand = \"" + sum + "\"\n");
  EXPECT_EQ(job.name, "a");
}

TEST(DeepKey, ASceneFileWithOneIsRefusedByItsLine) {
  namespace fs = std::filesystem;
  const fs::path d = fs::path(::testing::TempDir()) / "strata_deep_key";
  fs::create_directories(d);
  std::ofstream(d / "s.toml") << "[camera]\n" << parts(70) << " = 1\n";
  const auto issues = issues_of(
      "[[job]]\nname = \"r\"\ntype = \"render\"\nwidth = 4\nheight = 4\nspp = 1\n"
      "scene = \"s.toml\"\n",
      (d / "c.toml").string());
  ASSERT_FALSE(issues.empty());
  EXPECT_EQ(issues[0].file, (d / "s.toml").string());
  EXPECT_EQ(issues[0].line, 2);
  EXPECT_NE(issues[0].reason.find("dotted parts"), std::string::npos) << issues[0].reason;
}

}  // namespace
}  // namespace strata
