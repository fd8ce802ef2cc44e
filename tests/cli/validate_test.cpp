// End-to-end checks of what strata refuses: results that are not finite
// numbers fail their job (exit 1), and bad command-line values are usage
// errors (exit 2) with a message that says what is wrong.
#include <gtest/gtest.h>

#include "cli_support.hpp"

namespace {

using namespace strata::test;

const char* kSmall = R"([[job]]
name = "small"
dims = 2
integrand = "x[0] * x[1]"
samples = 100000
batch = 10000
)";

// Values of 1e155 are finite, but their squares are not: the error of a
// plain job cannot be estimated, and the job fails rather than report null.
TEST_F(Cli, ValuesWhoseSquaresOverflowFailTheJob) {
  auto cfg = write("a.toml", std::string(kSmall) +
                                 "\n[[job]]\nname = \"huge\"\ndims = 1\nintegrand = \"1e155\"\n"
                                 "samples = 10000\nsampler = \"plain\"\n");
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("huge"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("squares overflow double"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 of 2 jobs ok"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "small.json"));
  EXPECT_FALSE(fs::exists(out / "huge.json"));
}

// Each value is finite, their sum is not.
TEST_F(Cli, AnEstimateThatOverflowsFailsTheJob) {
  auto cfg = write("a.toml",
                   "[[job]]\nname = \"sum\"\ndims = 1\nintegrand = \"1.7e308 * (0.5 + x[0])\"\n"
                   "samples = 10000\n");
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("the estimate is not a finite number"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "sum.json"));
}

// The compiler's message for line 3 of the integrand names line 4 of it in
// the file (the \t escapes move columns only; the backslash joins lines 2
// and 3 of the file into the value's line 2).
TEST_F(Cli, CompilerMessagesPointAtTheFileLineThroughEscapes) {
  auto cfg = write("esc.toml",
                   "[[job]]\nname = \"esc\"\ndims = 1\nintegrand = \"\"\"\n"
                   "  real a = x[0];\\t\\tint q = 1;\n  real b = a \\\n     * 2;\n"
                   "  return b +* 3;\n\"\"\"\nsamples = 100\n");
  Proc r = run_strata("check " + cfg.string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("esc.toml:8:13:"), std::string::npos) << r.err;
}

}  // namespace
