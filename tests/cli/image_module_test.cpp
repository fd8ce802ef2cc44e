// Without the image module: a render job fails as a job that cannot write
// its images does, naming the file and how to get the module back, while
// an integrate job of the same run, which writes no image, runs.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <regex>

#include "cli_support.hpp"

namespace {

using strata::test::Cli;
using strata::test::Proc;
using strata::test::read_text;
using strata::test::run_strata;
namespace fs = std::filesystem;

TEST_F(Cli, WithoutTheImageModuleARenderFailsAndAnIntegralRuns) {
  // The shipped Cornell box at one sample per pixel.
  const std::string render = std::regex_replace(
      read_text(fs::path(STRATA_SOURCE_DIR) / "configs" / "cornell.toml"),
      std::regex("spp = 256"), "spp = 1");
  const auto cfg = write("both.toml", render + R"(
[[job]]
name = "line"
type = "integrate"
dims = 1
integrand = "return x[0];"
samples = 65536
seed = 1
)");
  const fs::path missing = dir / "no_such_image_module.so";
  ::setenv("STRATA_IMAGE_MODULE", missing.c_str(), 1);
  const Proc p = run_strata("run " + cfg.string() + " --out " + out.string());
  ::unsetenv("STRATA_IMAGE_MODULE");
  EXPECT_EQ(p.status, 1) << p.err;
  EXPECT_NE(p.err.find("cannot write " + (out / "cornell.exr").string() +
                       ": cannot load the image module"),
            std::string::npos)
      << p.err;
  EXPECT_NE(p.err.find(missing.string()), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("STRATA_IMAGE_MODULE"), std::string::npos) << p.err;
  EXPECT_TRUE(fs::exists(out / "line.json"));
  EXPECT_FALSE(fs::exists(out / "cornell.json"));
  EXPECT_FALSE(fs::exists(out / "cornell.exr"));
}

}  // namespace
