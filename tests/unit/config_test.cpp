// Config parsing and validation: each kind of bad input gives an issue that
// names the file, line and key.
#include "strata/config.hpp"

#include <gtest/gtest.h>

namespace strata {
namespace {

const char* kGood = R"([[job]]
name = "ok"
dims = 2
integrand = "x[0] * x[1]"
samples = 1000
)";

std::vector<ConfigIssue> issues_of(const std::string& text) {
  std::vector<ConfigIssue> issues;
  parse_config(text, "bad.toml", Overrides{}, issues);
  return issues;
}

// The single issue of `text`, checked to name `key` and mention `words`.
void expect_issue(const std::string& text, const std::string& key, const std::string& words,
                  int line = -1) {
  auto issues = issues_of(text);
  ASSERT_FALSE(issues.empty()) << "no issue for:\n" << text;
  bool found = false;
  for (const auto& i : issues) {
    if (i.key.find(key) != std::string::npos && i.reason.find(words) != std::string::npos) {
      found = true;
      EXPECT_EQ(i.file, "bad.toml");
      if (line >= 0) EXPECT_EQ(i.line, line) << i.str();
    }
  }
  EXPECT_TRUE(found) << "wanted key '" << key << "' and '" << words
                     << "', got: " << issues[0].str();
}

TEST(Config, GoodConfigHasDefaults) {
  std::vector<ConfigIssue> issues;
  auto jobs = parse_config(kGood, "good.toml", Overrides{}, issues);
  ASSERT_TRUE(issues.empty()) << issues[0].str();
  ASSERT_EQ(jobs.size(), 1u);
  const Job& j = jobs[0];
  EXPECT_EQ(j.name, "ok");
  EXPECT_EQ(j.integral().lower, std::vector<double>(2, 0.0));
  EXPECT_EQ(j.integral().upper, std::vector<double>(2, 1.0));
  EXPECT_EQ(j.sampler, Sampler::Stratified);
  EXPECT_EQ(j.integral().precision, Precision::Double);
  EXPECT_EQ(j.batch, 62u);  // samples / 16: at least 16 batches
  EXPECT_EQ(j.integral().integrand_line, 4);
  EXPECT_EQ(j.integral().integrand_column, 14);
}

TEST(Config, MultilineIntegrandStartsOnTheNextLine) {
  std::vector<ConfigIssue> issues;
  auto jobs = parse_config(
      "[[job]]\nname = \"m\"\ndims = 1\nintegrand = \"\"\"\n  return x[0];\n\"\"\"\nsamples = "
      "100\n",
      "m.toml", Overrides{}, issues);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].integral().integrand_line, 5);
  EXPECT_EQ(jobs[0].integral().integrand_column, 1);
}

TEST(Config, OverridesReplaceSeedAndSamples) {
  std::vector<ConfigIssue> issues;
  Overrides o;
  o.seed = 99;
  o.samples = 6400;
  auto jobs = parse_config(kGood, "good.toml", o, issues);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].seed, 99u);
  EXPECT_EQ(jobs[0].samples, 6400u);
}

// --precision (strata compare) replaces the config's precision, and the
// limits of single precision then hold the config to them.
TEST(Config, OverridePrecisionIsCheckedAsTheConfigsWouldBe) {
  std::vector<ConfigIssue> issues;
  Overrides o;
  o.precision = Precision::Single;
  auto jobs = parse_config(std::string(kGood) + "precision = \"double\"\n", "good.toml", o, issues);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].integral().precision, Precision::Single);
  o.precision = Precision::Double;
  jobs = parse_config(std::string(kGood) + "precision = \"single\"\n", "good.toml", o, issues);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].integral().precision, Precision::Double);
  ASSERT_TRUE(issues.empty()) << issues[0].str();

  o.precision = Precision::Single;
  const std::string tiny = std::string(kGood) + "params = { A = 1e-40 }\n";
  EXPECT_TRUE(parse_config(tiny, "tiny.toml", Overrides{}, issues).size() == 1 && issues.empty());
  EXPECT_TRUE(parse_config(tiny, "tiny.toml", o, issues).empty());
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_NE(issues[0].reason.find("underflows float"), std::string::npos) << issues[0].str();
}

TEST(Config, HashChangesWithTheNumbersOnly) {
  std::vector<ConfigIssue> issues;
  auto a = parse_config(kGood, "a.toml", Overrides{}, issues);
  auto b = parse_config(std::string("# a comment\n") + kGood, "b.toml", Overrides{}, issues);
  Overrides o;
  o.seed = 2;
  auto c = parse_config(kGood, "a.toml", o, issues);
  EXPECT_EQ(a[0].hash(), b[0].hash());
  EXPECT_NE(a[0].hash(), c[0].hash());
}

TEST(Config, SyntaxErrorHasALine) {
  expect_issue("[[job]]\nname = \"x\"\ndims = = 2\n", "", "", 3);
}

TEST(Config, UnknownKeySuggestsTheClosest) {
  expect_issue(std::string(kGood) + "sampels = 5\n", "job[0].sampels", "did you mean 'samples'", 6);
}

TEST(Config, UnknownTopLevelKey) {
  expect_issue(std::string("jobs = 1\n") + kGood, "jobs", "unknown");
}

TEST(Config, WrongTypes) {
  expect_issue("[[job]]\nname = \"a\"\ndims = \"two\"\nintegrand = \"1\"\nsamples = 10\n",
               "job[0].dims", "must be an integer", 3);
  expect_issue("[[job]]\nname = \"a\"\ndims = 1\nintegrand = 3\nsamples = 10\n", "job[0].integrand",
               "must be a string", 4);
  expect_issue("[[job]]\nname = \"a\"\ndims = 1\nintegrand = \"1\"\nsamples = \"many\"\n",
               "job[0].samples", "must be an integer", 5);
  expect_issue(
      "[[job]]\nname = \"a\"\ndims = 1\nintegrand = \"1\"\nsamples = 10\nparams = { A = \"x\" }\n",
      "job[0].params.A", "must be a number", 6);
}

TEST(Config, DimsOutOfRange) {
  expect_issue("[[job]]\nname = \"a\"\ndims = 0\nintegrand = \"1\"\nsamples = 10\n", "job[0].dims",
               "between 1 and", 3);
  expect_issue("[[job]]\nname = \"a\"\ndims = 100000\nintegrand = \"1\"\nsamples = 10\n",
               "job[0].dims", "between 1 and", 3);
}

TEST(Config, LowerNotBelowUpper) {
  expect_issue(
      "[[job]]\nname = \"a\"\ndims = 2\nlower = [0, 1]\nupper = [1, 1]\nintegrand = \"1\"\nsamples "
      "= 10\n",
      "job[0].upper", "axis 1", 5);
  expect_issue(
      "[[job]]\nname = \"a\"\ndims = 2\nlower = [0, 0, 0]\nintegrand = \"1\"\nsamples = 10\n",
      "job[0].lower", "dims = 2", 4);
}

TEST(Config, SamplesAndBatchAtLeastOne) {
  expect_issue("[[job]]\nname = \"a\"\ndims = 1\nintegrand = \"1\"\nsamples = 0\n",
               "job[0].samples", "at least 1", 5);
  expect_issue("[[job]]\nname = \"a\"\ndims = 1\nintegrand = \"1\"\nsamples = 10\nbatch = -3\n",
               "job[0].batch", "at least 1", 6);
}

TEST(Config, UnknownSampler) {
  expect_issue(std::string(kGood) + "sampler = \"stratifed\"\n", "job[0].sampler",
               "did you mean 'stratified'", 6);
}

TEST(Config, NameThatWouldEscapeTheOutDir) {
  for (const char* n : {"../evil", "a/b", "..", ""})
    expect_issue(
        std::string("[[job]]\nname = \"") + n + "\"\ndims = 1\nintegrand = \"1\"\nsamples = 10\n",
        "job[0].name", "not a valid job name", 2);
}

TEST(Config, StratifiedNeedsTwoBatches) {
  expect_issue("[[job]]\nname = \"a\"\ndims = 1\nintegrand = \"1\"\nsamples = 10\nbatch = 10\n",
               "job[0].batch", "at least 2 batches", 6);
}

// A parameter name is checked character by character: a pattern matcher
// that recursed on each one would overflow the stack on a key this long.
TEST(Config, LongParameterNames) {
  const std::string longest(kMaxParamName, 'q');
  std::vector<ConfigIssue> issues;
  auto jobs = parse_config(std::string(kGood) + "params = { " + longest + " = 1 }\n", "long.toml",
                           Overrides{}, issues);
  ASSERT_TRUE(issues.empty()) << issues[0].str();
  ASSERT_EQ(jobs.size(), 1u);
  ASSERT_EQ(jobs[0].integral().params.size(), 1u);
  EXPECT_EQ(jobs[0].integral().params[0].name, longest);
  const std::string name(300000, 'q');
  expect_issue(std::string(kGood) + "params = { " + name + " = 1 }\n", "job[0].params.q",
               "is 300000 characters long; the limit is 64", 6);
  expect_issue(std::string(kGood) + "params = { \"" + name + "-\" = 1 }\n", "job[0].params.q",
               "is 300001 characters long", 6);
  expect_issue(std::string(kGood) + "params = { \"q-\" = 1 }\n", "job[0].params.q-",
               "cannot name a parameter", 6);
}

TEST(Config, EveryProblemIsReported) {
  auto issues = issues_of("[[job]]\nname = \"a\"\ndims = 0\nintegrand = 3\nsamples = 0\nfoo = 1\n");
  EXPECT_GE(issues.size(), 4u);
}

TEST(Config, MissingKeys) {
  expect_issue("[[job]]\nname = \"a\"\ndims = 1\nsamples = 10\n", "job[0].integrand", "missing", 1);
  expect_issue("[[job]]\nintegrand = \"1\"\ndims = 1\nsamples = 10\n", "job[0].name", "missing", 1);
}

TEST(Config, DuplicateNamesAcrossFilesAreRefused) {
  const std::string dir = ::testing::TempDir() + "/strata_dup";
  std::filesystem::create_directories(dir);
  for (const char* f : {"/a.toml", "/b.toml"}) {
    FILE* fp = std::fopen((dir + f).c_str(), "w");
    std::fputs(kGood, fp);
    std::fclose(fp);
  }
  try {
    load_configs({dir + "/a.toml", dir + "/b.toml"}, Overrides{});
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.issues().size(), 1u);
    EXPECT_NE(e.issues()[0].reason.find("also used at"), std::string::npos);
  }
}

TEST(Config, MissingFile) {
  EXPECT_THROW(load_configs({"/nonexistent/strata.toml"}, Overrides{}), ConfigError);
}

TEST(Config, ClosestKey) {
  EXPECT_EQ(closest_key("sampels", {"samples", "sampler"}), "samples");
  EXPECT_EQ(closest_key("zzzzzz", {"samples", "sampler"}), "");
}

}  // namespace
}  // namespace strata
