// What the config reader refuses before any build: OpenCL C that would read
// host files, integrands with no value, texts, names and counts past their
// limits, parameters and bounds that single precision cannot hold, domains
// whose volume double cannot hold. And where the integrand's lines are in
// the file, TOML escapes and line-ending backslashes included.
#include <gtest/gtest.h>

#include <string>

#include "config/c_text.hpp"
#include "core/counts.hpp"
#include "integrate/integrate_source.hpp"
#include "strata/config.hpp"

namespace strata {
namespace {

std::vector<ConfigIssue> issues_of(const std::string& text) {
  std::vector<ConfigIssue> issues;
  parse_config(text, "bad.toml", Overrides{}, issues);
  return issues;
}

// Some issue names `key` and says `words` (at `line` if given).
::testing::AssertionResult has_issue(const std::string& text, const std::string& key,
                                     const std::string& words, int line = -1) {
  auto issues = issues_of(text);
  std::string all;
  for (const auto& i : issues) {
    all += "\n  " + i.str();
    if (i.file == "bad.toml" && i.key.find(key) != std::string::npos &&
        i.reason.find(words) != std::string::npos && (line < 0 || i.line == line))
      return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "wanted " << key << " '" << words << "' at line " << line
                                       << ", got:" << (all.empty() ? " nothing" : all);
}

std::string job_with(const std::string& keys) {
  return "[[job]]\nname = \"j\"\ndims = 1\nsamples = 1000\n" + keys;
}

// A multi-line literal string: the text reaches the compiler as written.
std::string integrand(const std::string& text) {
  return job_with("integrand = '''\n" + text + "\n'''\n");
}

TEST(Sandbox, EverySpellingOfAnIncludeIsRefusedAtItsLine) {
  // The integrand starts on line 6; each directive is on its second line.
  for (const std::string d :
       {"#include \"/etc/passwd\"", "  #  include </etc/passwd>", "#inc\\\nlude \"/etc/passwd\"",
        "%:include </etc/passwd>", "%: include </etc/passwd>", "??=include </etc/passwd>",
        "#include_next <stdio.h>", "#import \"/etc/passwd\"", "#embed \"/etc/passwd\"",
        "# /* a comment */ include <x.h>", "#/*\n*/include <x.h>",
        "#if __has_include(</etc/passwd>)\n#endif", "#ifdef __has_embed\n#endif"}) {
    EXPECT_TRUE(has_issue(integrand("real a = x[0];\n" + d + "\nreturn a;"), "job[0].integrand",
                          "is refused", 7))
        << d;
  }
}

TEST(Sandbox, IncludeInCommentsAndStringsIsOnlyText) {
  EXPECT_TRUE(issues_of(integrand("// #include <x.h>\n/* #include <y.h> */ return x[0];")).empty());
  EXPECT_TRUE(issues_of(integrand("real a = x[0]; // \"\n#define Q 1\nreturn a * Q;")).empty());
}

TEST(Sandbox, ImportanceExpressionsAreCheckedToo) {
  EXPECT_TRUE(has_issue(job_with("integrand = \"x[0]\"\nimportance = { method = \"rejection\", "
                                 "pdf = \"\"\"\n#include <a.h>\n1\"\"\", max = 1 }\n"),
                        "importance.pdf", "#include is refused"));
}

TEST(Integrand, OnlyCommentsOrNoReturnIsAConfigError) {
  EXPECT_TRUE(has_issue(job_with("integrand = \"// return x[0]\"\n"), "job[0].integrand",
                        "only comments", 5));
  EXPECT_TRUE(has_issue(job_with("integrand = \"real y = x[0]; /* return y; */\"\n"),
                        "job[0].integrand", "no return statement", 5));
  EXPECT_TRUE(has_issue(job_with("integrand = \"real y = x[0]; // return y;\"\n"),
                        "job[0].integrand", "no return statement", 5));
  EXPECT_TRUE(has_issue(job_with("integrand = 'real y = 1; char* s = \"return\";'\n"),
                        "job[0].integrand", "no return statement", 5));
}

TEST(Integrand, ABodyIsOneWithAReturnToken) {
  EXPECT_TRUE(integrand_is_body("return x[0];"));
  EXPECT_TRUE(integrand_is_body("real a = 1;\nret\\\nurn a;"));
  EXPECT_FALSE(integrand_is_body("x[0] /* return */"));
  EXPECT_FALSE(integrand_is_body("returns(x[0])"));
  EXPECT_FALSE(integrand_is_body("x[0] // return"));
}

TEST(Integrand, LinesAreTheFilesThroughEscapesAndLineEndingBackslashes) {
  // Lines 5 to 8 of the file; the value's lines are 5, 6 (with the
  // backslash-joined 7), 8, and 9 where the closing delimiter is.
  const std::string text =
      "[[job]]\nname = \"j\"\ndims = 1\nintegrand = \"\"\"\n"
      "  real a = x[0];\\t\\tint q = 1;\n"
      "  real b = a \\\n"
      "     * 2;\n"
      "  return b +* 3;\n\"\"\"\nsamples = 100\n";
  std::vector<ConfigIssue> issues;
  auto jobs = parse_config(text, "esc.toml", Overrides{}, issues);
  ASSERT_EQ(jobs.size(), 1u);
  const Integral& in = jobs[0].integral();
  EXPECT_EQ(in.integrand_line, 5);
  EXPECT_EQ(in.integrand_lines, (std::vector<int>{5, 6, 8, 9}));
  const std::string src = integrate_source(jobs[0], 1, true);
  EXPECT_NE(src.find("#line 8 \"esc.toml\"\n  return b +* 3;"), std::string::npos) << src;
  // Without positions the source does not depend on where the text was.
  EXPECT_EQ(integrate_source(jobs[0], 1, false).find("#line 8"), std::string::npos);
  // A \n escape is a line of the value on the same line of the file.
  auto one = parse_config(
      "[[job]]\nname = \"k\"\ndims = 1\nintegrand = \"real a = 1;\\nreturn a;\"\nsamples = 10\n",
      "n.toml", Overrides{}, issues);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].integral().integrand_lines, (std::vector<int>{4, 4}));
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

TEST(Limits, NamesAndCountsPastTheirLimitsAreRefusedWithTheSize) {
  EXPECT_TRUE(has_issue("[[job]]\nname = \"" + std::string(30000, 'n') +
                            "\"\ndims = 1\nintegrand = \"1\"\nsamples = 10\n",
                        "job[0].name", "is 30000 characters long; the limit is 200", 2));
  std::string params = "params = { ";
  for (std::size_t i = 0; i <= kMaxParams; ++i)
    params += (i ? ", p" : "p") + std::to_string(i) + " = 1";
  EXPECT_TRUE(has_issue(job_with("integrand = \"1\"\n" + params + " }\n"), "job[0].params",
                        "holds 257 parameters; the limit is 256"));
  const std::string big = "return x[0]" + std::string(kMaxSourceBytes, ' ') + ";";
  EXPECT_TRUE(has_issue(job_with("integrand = '''" + big + "'''\n"), "job[0].integrand",
                        "bytes long; the limit is 16384"));
  EXPECT_TRUE(has_issue(job_with("integrand = \"1\"\nimportance = { method = \"rejection\", "
                                 "pdf = '''" +
                                 big + "''', max = 1 }\n"),
                        "importance.pdf", "the limit is 16384"));
}

TEST(Limits, AConfigPathPastTheLimitIsAnIssue) {
  auto c = read_configs({std::string(kMaxPathBytes + 1, 'p')}, Overrides{});
  ASSERT_EQ(c.issues.size(), 1u);
  EXPECT_NE(c.issues[0].reason.find("the limit is 4096"), std::string::npos) << c.issues[0].str();
}

TEST(Names, ParametersNamedLikeOpenClBuiltInsAreRefused) {
  for (const char* name : {"exp",
                           "M_PI",
                           "M_PI_F",
                           "float4",
                           "double16",
                           "get_global_id",
                           "convert_int_sat",
                           "as_float",
                           "native_sin",
                           "half_cos",
                           "INFINITY",
                           "FLT_MAX",
                           "CLK_LOCAL_MEM_FENCE",
                           "kernel",
                           "global",
                           "restrict",
                           "__x",
                           "_Q",
                           "DIMS",
                           "x",
                           "real",
                           "strata_a",
                           "vload4",
                           "atomic_add",
                           "size_t",
                           "select",
                           "mad",
                           "clamp"})
    EXPECT_TRUE(
        has_issue(job_with("integrand = \"1\"\nparams = { " + std::string(name) + " = 1 }\n"),
                  std::string("job[0].params.") + name, "choose another name", 6))
        << name;
  // Names that only begin like a built-in are free.
  for (const char* name : {"half_width", "getter", "intensity", "float_", "exponent", "M_0",
                           "native", "xs", "_a", "cosine", "A"})
    EXPECT_TRUE(
        issues_of(job_with("integrand = \"1\"\nparams = { " + std::string(name) + " = 1 }\n"))
            .empty())
        << name;
}

TEST(Names, ControlCharactersAreEscapedInMessages) {
  auto issues = issues_of(std::string("[[job]]\nname = \"a\\u0000b\\u001b[2J\"\ndims = 1\n") +
                          "integrand = \"1\"\nsamples = 10\n");
  ASSERT_FALSE(issues.empty());
  EXPECT_NE(issues[0].reason.find("'a\\0b\\x1b[2J'"), std::string::npos) << issues[0].reason;
  EXPECT_EQ(issues[0].reason.find('\0'), std::string::npos);
  EXPECT_EQ(issues[0].reason.find('\x1b'), std::string::npos);
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

TEST(Scales, SinglePrecisionParametersAndBoundsMustFitAFloat) {
  const std::string single = "precision = \"single\"\nintegrand = \"A * x[0]\"\n";
  EXPECT_TRUE(has_issue(job_with(single + "params = { A = 1e-50 }\n"), "job[0].params.A",
                        "1e-50 underflows float (to a denormal or 0); single precision holds "
                        "magnitudes from ~1.18e-38 to ~3.40e38",
                        7));
  EXPECT_TRUE(has_issue(job_with(single + "params = { A = 1e-39 }\n"), "job[0].params.A",
                        "underflows float"));
  EXPECT_TRUE(has_issue(job_with(single + "params = { A = 1e300 }\n"), "job[0].params.A",
                        "1e+300 overflows float"));
  EXPECT_TRUE(has_issue(job_with(single + "params = { A = 1 }\nupper = 1e39\n"), "job[0].upper",
                        "1e+39 on axis 0 overflows float"));
  EXPECT_TRUE(has_issue(job_with(single + "params = { A = 1 }\nlower = -3e38\nupper = 3e38\n"),
                        "job[0].upper", "the width upper - lower = 6e+38 on axis 0 overflows"));
  // The same values are fine in double, and 0 and integers in single.
  EXPECT_TRUE(issues_of(job_with("integrand = \"A * x[0]\"\nparams = { A = 1e-50 }\n")).empty());
  EXPECT_TRUE(
      issues_of(job_with(single + "params = { A = 0.0, B = 1e-30, N = 10000000000 }\n")).empty());
}

TEST(Scales, AVolumeDoubleCannotHoldIsAConfigError) {
  EXPECT_TRUE(has_issue(job_with("integrand = \"1\"\nlower = -1e308\nupper = 1e308\n"),
                        "job[0].upper", "overflows double", 7));
  EXPECT_TRUE(
      has_issue("[[job]]\nname = \"j\"\ndims = 2\nsamples = 100\nintegrand = \"1\"\n"
                "upper = 1e200\n",
                "job[0].upper", "volume (the product of its widths) overflows double"));
  EXPECT_TRUE(
      has_issue("[[job]]\nname = \"j\"\ndims = 2\nsamples = 100\nintegrand = \"1\"\n"
                "upper = 1e-160\n",
                "job[0].upper", "below double's smallest normal number"));
  EXPECT_TRUE(
      has_issue("[[job]]\nname = \"j\"\ndims = 171\ndomain = \"simplex\"\nsamples = 100\n"
                "integrand = \"1\"\n",
                "job[0].dims", "1/dims! underflows double beyond dims = 170", 3));
  std::vector<ConfigIssue> issues;
  auto jobs = parse_config(
      "[[job]]\nname = \"j\"\ndims = 170\ndomain = \"simplex\"\n"
      "samples = 100\nintegrand = \"1\"\n",
      "ok.toml", Overrides{}, issues);
  ASSERT_TRUE(issues.empty()) << issues[0].str();
  EXPECT_GT(jobs[0].measure(), 1e-307);  // 1/170! = 1.38e-307
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

TEST(Limits, SampleCountsPastTheMaximumSaySo) {
  EXPECT_TRUE(has_issue("[[job]]\nname = \"j\"\ndims = 1\nintegrand = \"1\"\nsamples = 9.3e18\n",
                        "job[0].samples", "must be at most 9000000000000000000 (9e18)", 5));
  EXPECT_TRUE(has_issue(
      "[[job]]\nname = \"j\"\ndims = 1\nintegrand = \"1\"\nsamples = 9223372036854775807\n",
      "job[0].samples", "must be at most 9000000000000000000"));
  std::string why;
  EXPECT_FALSE(parse_count("9.3e18", &why));
  EXPECT_NE(why.find("at most 9000000000000000000"), std::string::npos) << why;
  EXPECT_FALSE(parse_count("18446744073709551616", &why));
  EXPECT_NE(why.find("at most"), std::string::npos) << why;
  EXPECT_FALSE(parse_count("1e400", &why));
  EXPECT_NE(why.find("at most"), std::string::npos) << why;
  EXPECT_EQ(parse_count("9000000000000000000", &why), kMaxCount);
  EXPECT_EQ(parse_count("9e18", &why), kMaxCount);
  EXPECT_FALSE(parse_count("0.5", &why));
  EXPECT_NE(why.find("not a whole number"), std::string::npos) << why;
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

TEST(Limits, LongRunsOfPrefixOperatorsAreRefused) {
  using cfg::longest_prefix_run;
  using cfg::scan_c_text;
  EXPECT_EQ(longest_prefix_run(scan_c_text("!!!x[0]")), 3);
  EXPECT_EQ(longest_prefix_run(scan_c_text("-(real)(float)- x[0] * -2")), 4);
  EXPECT_EQ(longest_prefix_run(scan_c_text("a - b - c - 1e-5 + 2.5E+3")), 0);
  EXPECT_EQ(longest_prefix_run(scan_c_text("f(x[0]) * (a + b) - -c")), 1);
  EXPECT_EQ(longest_prefix_run(scan_c_text("!(!(!(x[0])))")), 3);
  // Past a few thousand in a row the compiler crashes; the limit is well below.
  EXPECT_TRUE(has_issue(job_with("integrand = \"" + std::string(3000, '!') + "x[0]\"\n"),
                        "job[0].integrand", "has 3000 prefix operators or casts in a row", 5));
  std::string casts;
  for (int i = 0; i < 300; ++i) casts += "(real)";
  EXPECT_TRUE(has_issue(job_with("integrand = \"" + casts + "x[0]\"\n"), "job[0].integrand",
                        "the limit is 256"));
  EXPECT_TRUE(issues_of(job_with("integrand = \"" + std::string(256, '-') + "x[0]\"\n")).empty());
}

}  // namespace
}  // namespace strata
