#pragma once
// The commands of the strata executable: each prints what it did and
// returns its exit status. All configs are validated and all kernels built
// before any job runs; a refused run writes nothing.
#include <iosfwd>

#include "run/merge.hpp"
#include "run/request.hpp"
#include "run/sweep.hpp"

namespace strata {

int run_command(const RunRequest& req, std::ostream& out, std::ostream& err);
// Validates configs and builds their kernels; runs nothing, writes nothing.
int check_command(const RunRequest& req, std::ostream& out, std::ostream& err);
int devices_command(std::ostream& out, std::ostream& err);

}  // namespace strata
