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

// Each bad value: exit 2, a message that says what is wrong, nothing run.
struct BadArg {
  const char* what;
  std::string args;    // after "run CONFIG --out OUT"
  const char* expect;  // text stderr must hold
};
class BadArgs : public Cli, public ::testing::WithParamInterface<BadArg> {};

TEST_P(BadArgs, ExitTwoSayingWhatIsWrong) {
  const BadArg& b = GetParam();
  auto cfg = write("a.toml", kSmall);
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string() + " " + b.args);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(b.expect), std::string::npos) << r.err;
  EXPECT_EQ(files_in_out(), 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadArgs,
    ::testing::Values(
        BadArg{"seed_negative", "--seed -5",
               "'-5' is not a seed: give a whole number from 0 to "
               "18446744073709551615"},
        BadArg{"seed_overflow", "--seed 18446744073709551616", "is not a seed"},
        BadArg{"work_group_negative", "--work-group-size -3",
               "'-3' is not a work-group size: give a whole number from 1 to 4096"},
        BadArg{"work_group_zero", "--work-group-size 0", "is not a work-group size"},
        BadArg{"checkpoint_nan", "--checkpoint-every nan", "'nan' is not a number of seconds"},
        BadArg{"checkpoint_inf", "--checkpoint-every inf", "is not a number of seconds"},
        BadArg{"sampler_empty", "--sampler ''", "name at least one sampler"},
        BadArg{"shard_count", "--shard 0/1000000000",
               "the count N must be a whole number from 1 to 1000000"},
        BadArg{"shard_index", "--shard 4/4",
               "the index I must be a whole number from 0 to N-1 = 3"},
        BadArg{"shard_empty", "--shard ''", "is not I/N"},
        BadArg{"samples_too_many", "--samples 9.3e18",
               "is more samples than strata takes: at most 9000000000000000000"},
        BadArg{"device_long", "--device " + std::string(30000, '7'), "the limit is 256"}),
    [](const auto& info) { return std::string(info.param.what); });

TEST_F(Cli, AnOutPathPastTheLimitIsRefused) {
  auto cfg = write("a.toml", kSmall);
  Proc r = run_strata("run " + cfg.string() + " --out " + std::string(5000, 'o'));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("the path is 5000 bytes long; the limit is 4096"), std::string::npos)
      << r.err;
}

TEST_F(Cli, TheLargestSeedIsASeed) {
  auto cfg = write("a.toml", kSmall);
  Proc r =
      run_strata("run " + cfg.string() + " -q --seed 18446744073709551615 --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_json(out / "small.json")["seed"].get<std::uint64_t>(), UINT64_MAX);
}

TEST_F(Cli, AnUnknownCommandSuggestsTheClosest) {
  Proc r = run_strata("runn");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown command 'runn' (did you mean 'run'?)"), std::string::npos) << r.err;
  Proc c = run_strata("chek x.toml");
  EXPECT_EQ(c.status, 2);
  EXPECT_NE(c.err.find("did you mean 'check'?"), std::string::npos) << c.err;
}

TEST_F(Cli, ControlCharactersInNamesAreEscaped) {
  auto cfg = write("a.toml",
                   "[[job]]\nname = \"a\\u0000b\\u001b[2J\"\ndims = 1\n"
                   "integrand = \"x[0]\"\nsamples = 100\n");
  Proc r = run_strata("check " + cfg.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("'a\\0b\\x1b[2J'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos);
  Proc d = run_strata("run " + cfg.string() + " --device $(printf 'x\\033y')");
  EXPECT_EQ(d.err.find('\x1b'), std::string::npos) << d.err;
}

}  // namespace
