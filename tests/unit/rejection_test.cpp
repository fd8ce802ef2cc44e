// Rejection importance sampling: settings that make no sense are refused
// with an issue on their key.
#include <gtest/gtest.h>

#include <string>

#include "config_support.hpp"

namespace strata {
namespace {

TEST(Rejection, ConfigErrorsNameTheKey) {
  const std::string head =
      "[[job]]\nname = \"r\"\ndims = 1\nintegrand = \"x[0]\"\nsamples = 1000\n";
  auto expect = [&](const std::string& extra, const std::string& key, const std::string& words) {
    test::expect_config_issue(head + extra, key, words);
  };

  expect("importance = { method = \"rejection\", pdf = \"1\" }\n", "importance.max", "above 0");
  expect("importance = { method = \"rejection\", max = 1.0 }\n", "importance.pdf", "expression");
  expect("importance = { method = \"rejection\", pdf = \"1\", max = -1.0 }\n", "importance.max",
         "above 0");
  expect("importance = { method = \"rejection\", pdf = \"1\", max = 1.0, exponent = 2 }\n",
         "importance.exponent", "rejection");
  expect(
      "sampler = \"vegas\"\n"
      "importance = { method = \"rejection\", pdf = \"1\", max = 1.0 }\n",
      "importance", "vegas");
}

}  // namespace
}  // namespace strata
