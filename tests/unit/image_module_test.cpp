// Loading the image module: the build's own is found with nothing set;
// STRATA_IMAGE_MODULE, when set, is the only place looked in, and a module
// that is not there gives an error with the path tried, dlopen's reason and
// the fix.
#include "run/image_module.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>

namespace strata {
namespace {

namespace fs = std::filesystem;

TEST(ImageModule, TheBuildsOwnIsFoundWithNothingSet) {
  ASSERT_EQ(std::getenv("STRATA_IMAGE_MODULE"), nullptr);
  const ImageModule m = load_image_module();
  ASSERT_NE(m.api, nullptr) << m.error;
  EXPECT_EQ(m.api->abi, STRATA_IMAGE_ABI);
}

TEST(ImageModule, AMissingOneSaysWhereItLookedWhyAndTheFix) {
  const fs::path missing = fs::path(::testing::TempDir()) / "strata_no_such_image_module.so";
  ::setenv("STRATA_IMAGE_MODULE", missing.c_str(), 1);
  const std::vector<fs::path> paths = image_module_paths();
  const ImageModule m = load_image_module();
  ::unsetenv("STRATA_IMAGE_MODULE");
  EXPECT_EQ(paths, std::vector<fs::path>{missing});
  EXPECT_EQ(m.api, nullptr);
  EXPECT_NE(m.error.find("cannot load the image module"), std::string::npos) << m.error;
  EXPECT_NE(m.error.find(missing.string() + ": "), std::string::npos) << m.error;
  EXPECT_NE(m.error.find("No such file or directory"), std::string::npos) << m.error;  // dlerror
  EXPECT_NE(m.error.find("--target strata_image"), std::string::npos) << m.error;
  EXPECT_NE(m.error.find("set STRATA_IMAGE_MODULE"), std::string::npos) << m.error;
}

}  // namespace
}  // namespace strata
