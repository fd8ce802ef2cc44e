#pragma once
// What every command that runs jobs does first, and says the same way: read
// the configs (every problem listed; with --keep-going the valid jobs go
// on), open the device, and build each job's kernels.
#include <iosfwd>
#include <memory>
#include <optional>

#include "cl/device.hpp"
#include "cl/program_cache.hpp"
#include "cli/request.hpp"
#include "core/kind.hpp"

namespace strata {

// The request's configs with `overrides`, every problem printed. nullopt
// when nothing may run: problems without --keep-going (say so when
// `hint`), or no valid job. With --keep-going, "<verb> the N valid jobs".
std::optional<LoadedConfigs> read_request_configs(const RunRequest& req, const Overrides& overrides,
                                                  const std::string& verb, bool hint,
                                                  std::ostream& err);

// The request's device, named on `out` unless quiet; nullopt (and why, on
// err) when there is none that fits.
std::optional<Device> open_request_device(const RunRequest& req, std::ostream& out,
                                          std::ostream& err);

// The job's kernels built (and, with `warm`, warmed up); nullptr after
// printing why not: the compiler's log, pointing into the config, or what
// else went wrong (after `what`, which names the part of the job). With
// `refused`, what else went wrong (the kind refusing the job, a device
// error) is put there instead of printed; a compiler's log is printed all
// the same.
std::unique_ptr<PreparedJob> build_job(Device& device, ProgramCache& cache, const Job& job,
                                       const RunRequest& req, bool warm, std::ostream& err,
                                       const std::string& what = "",
                                       std::string* refused = nullptr);

}  // namespace strata
