// Batches of configs: everything is validated before anything runs; with
// --keep-going the valid jobs run anyway; a failing job does not stop the
// others; the summary table says what happened to each.
#include <gtest/gtest.h>

#include <fstream>

#include "cli_support.hpp"

namespace {

using namespace strata::test;

std::string job(const std::string& name, const std::string& integrand,
                const std::string& extra = "") {
  return "[[job]]\nname = \"" + name + "\"\ndims = 2\nintegrand = \"" + integrand +
         "\"\nsamples = 100000\n" + extra;
}

TEST_F(Cli, BadConfigsStopEverythingUnlessKeepGoing) {
  auto good = write("good.toml", job("good", "x[0] * x[1]", "exact = 0.25\n"));
  auto bad1 = write("bad1.toml", job("b1", "1.0", "sampels = 3\n"));
  auto bad2 =
      write("bad2.toml", "[[job]]\nname = \"b2\"\ndims = -1\nintegrand = \"1\"\nsamples = 5\n");
  const std::string files = good.string() + " " + bad1.string() + " " + bad2.string();
  Proc r = run_strata("run " + files + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad1.toml:6"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad2.toml:3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was run"), std::string::npos) << r.err;
  EXPECT_EQ(files_in_out(), 0u);

  Proc k = run_strata("run " + files + " --keep-going --out " + out.string());
  EXPECT_EQ(k.status, 1) << k.err;
  EXPECT_NE(k.err.find("bad1.toml:6"), std::string::npos) << k.err;
  EXPECT_NE(k.err.find("bad2.toml:3"), std::string::npos) << k.err;
  EXPECT_TRUE(fs::exists(out / "good.json"));
  EXPECT_EQ(files_in_out(), 1u);
  EXPECT_NE(k.out.find("2 config errors"), std::string::npos) << k.out;
}

TEST_F(Cli, KeepGoingSkipsAKernelThatDoesNotCompile) {
  auto cfg = write("a.toml", job("fine", "x[0]") + job("broken", "x[0] +* 2"));
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(files_in_out(), 0u);
  Proc k = run_strata("run " + cfg.string() + " -k --out " + out.string());
  EXPECT_EQ(k.status, 1) << k.err;
  EXPECT_TRUE(fs::exists(out / "fine.json"));
  EXPECT_FALSE(fs::exists(out / "broken.json"));
  EXPECT_NE(k.out.find("build error"), std::string::npos) << k.out;
}

// A job that fails while running (here: every sample is NaN) is reported and
// the jobs after it still run; the table lists each with its status.
TEST_F(Cli, AFailingJobIsIsolatedAndTheSummaryListsEveryJob) {
  auto cfg = write("a.toml", job("first", "x[0]", "exact = 0.5\n") + job("poison", "NAN") +
                                 job("last", "x[1] * x[1]"));
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(fs::exists(out / "first.json"));
  EXPECT_TRUE(fs::exists(out / "last.json"));
  EXPECT_FALSE(fs::exists(out / "poison.json"));
  EXPECT_NE(r.err.find("job 'poison' failed: every sample was NaN"), std::string::npos) << r.err;
  const auto table = r.out.substr(r.out.find("job  "));
  EXPECT_NE(table.find("estimate ± stderr"), std::string::npos) << table;
  for (const char* row : {"first   ok", "poison  failed", "last    ok"})
    EXPECT_NE(table.find(row), std::string::npos) << row << "\n" << table;
  const auto est = read_json(out / "first.json")["estimate"].get<double>();
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", est);
  EXPECT_NE(table.find(buf), std::string::npos) << "the table shows the estimate\n" << table;
  EXPECT_NE(table.find("2 of 3 jobs ok"), std::string::npos) << table;
}

TEST_F(Cli, ADirectoryOfManyJobsRunsInOneProcess) {
  std::string text;
  for (int i = 0; i < 30; ++i)
    text +=
        job("j" + std::to_string(i), "x[0] * a", "params = { a = " + std::to_string(i) + ".0 }\n");
  write("many.toml", text);
  Proc r = run_strata("run " + dir.string() + " --samples 1e4 --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(files_in_out(), 30u);
  EXPECT_NE(r.out.find("30 of 30 jobs ok"), std::string::npos) << r.out;
}

}  // namespace
