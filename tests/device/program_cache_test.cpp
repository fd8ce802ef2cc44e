// The program cache: a second build of the same source compiles nothing,
// from memory within a process and from disk across processes.
#include "cl/program_cache.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "cl/kernel_source.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

TEST(ProgramCache, SecondBuildIsAHit) {
  const fs::path dir = fs::path(::testing::TempDir()) / "strata_cache_test";
  fs::remove_all(dir);
  // A source unique to this test run, so the disk cache starts cold.
  const std::string src = "__kernel void k(__global int* o) { o[0] = " +
                          std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                          "; }\n";
  {
    ProgramCache c(dir);
    c.build(test::device(), src, build_options());
    EXPECT_EQ(c.stats().compiles, 1);
    c.build(test::device(), src, build_options());
    EXPECT_EQ(c.stats().compiles, 1);
    EXPECT_EQ(c.stats().memory_hits, 1);
  }
  {
    ProgramCache c(dir);  // a new process, as far as the cache can tell
    cl::Program p = c.build(test::device(), src, build_options());
    EXPECT_EQ(c.stats().compiles, 0);
    EXPECT_EQ(c.stats().disk_hits, 1);
    cl::Kernel k(p, "k");  // and the program it gave is usable
    EXPECT_EQ(k.getInfo<CL_KERNEL_FUNCTION_NAME>(), "k");
  }
  {
    // Other options are another program.
    ProgramCache c(dir);
    c.build(test::device(), src, build_options() + " -DOTHER=1");
    EXPECT_EQ(c.stats().compiles, 1);
  }
}

TEST(ProgramCache, FailuresAreRememberedToo) {
  const fs::path dir = fs::path(::testing::TempDir()) / "strata_cache_fail";
  fs::remove_all(dir);
  const std::string src = "__kernel void k() { this does not compile; }\n";
  std::string log;
  {
    ProgramCache c(dir);
    EXPECT_FALSE(c.try_build(test::device(), src, build_options(), &log));
    EXPECT_EQ(c.stats().compiles, 1);
    EXPECT_FALSE(log.empty());
  }
  ProgramCache c(dir);
  std::string again;
  EXPECT_FALSE(c.try_build(test::device(), src, build_options(), &again));
  EXPECT_EQ(c.stats().compiles, 0);
  EXPECT_EQ(again, log);
}

TEST(ProgramCache, CorruptEntryIsRebuilt) {
  const fs::path dir = fs::path(::testing::TempDir()) / "strata_cache_corrupt";
  fs::remove_all(dir);
  const std::string src = "__kernel void k(__global int* o) { o[0] = 42; }\n";
  { ProgramCache(dir).build(test::device(), src, build_options()); }
  for (const auto& e : fs::directory_iterator(dir)) {
    std::FILE* f = std::fopen(e.path().c_str(), "r+b");
    std::fseek(f, 200, SEEK_SET);
    std::fputs("garbage garbage garbage", f);
    std::fclose(f);
  }
  ProgramCache c(dir);
  c.build(test::device(), src, build_options());
  EXPECT_EQ(c.stats().compiles, 1);
  EXPECT_EQ(c.stats().disk_hits, 0);
}

}  // namespace
}  // namespace strata
