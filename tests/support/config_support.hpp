#pragma once
// Shared by the tests: jobs made from TOML text through the real config
// parser, and checks on the issues it reports. Host code only: no device, no
// child process, so every test binary may use it.
#include <gtest/gtest.h>

#include <string>

#include "strata/config.hpp"

namespace strata::test {

// Parses a config holding exactly one job; fails the test on any issue.
Job job_from_toml(const std::string& toml);

// Parses `toml` (file "t.toml") and checks that some issue's key contains
// `key` and its reason contains `words`.
void expect_config_issue(const std::string& toml, const std::string& key, const std::string& words);

}  // namespace strata::test
