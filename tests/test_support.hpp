#pragma once
// Shared by the tests: one device and one program cache for the whole test
// binary, and jobs made from TOML text through the real config parser. A
// missing OpenCL device fails the tests; it never skips them.
#include <gtest/gtest.h>

#include <string>

#include "strata/config.hpp"
#include "strata/device.hpp"
#include "strata/integrator.hpp"
#include "strata/program_cache.hpp"

namespace strata::test {

Device& device();
ProgramCache& cache();

// Parses a config holding exactly one job; fails the test on any issue.
Job job_from_toml(const std::string& toml);

// Builds and runs a job on the test device; *lanes (if given) receives the
// build's lanes per work-item.
Estimate integrate(const Job& job, std::size_t work_group_size = 0, int* lanes = nullptr);

// |estimate - exact| in units of the reported standard error.
double z_score(const Estimate& e, double exact);

}  // namespace strata::test
