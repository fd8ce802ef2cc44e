#pragma once
// Where a kind of job plugs in: prepare_job turns a Job into the prepared
// job of its kind ("integrate", with vegas among its samplers; "render").
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "cl/device.hpp"
#include "cl/program_cache.hpp"
#include "core/kind.hpp"

namespace strata {

// Builds the job's kernels through the cache; throws BuildError for code
// that does not compile, std::runtime_error for what the device lacks.
std::unique_ptr<PreparedJob> prepare_job(Device& device, ProgramCache& cache, const Job& job,
                                         std::size_t work_group_size = 0);

// Device-free, for replaying a kind's batch records (merge, sweeps): the
// reduction its batches merge into, and the result of one.
std::unique_ptr<Reduction> start_reduction(const Job& job);
Result result_of(const Job& job, const Reduction& r);
// The reduction of a job whose kind shards over its tallies, from its
// shards' saved reductions in shard order; throws std::runtime_error for
// kinds that shard over batches or parts that do not fit together.
std::unique_ptr<Reduction> join_tally_shards(const Job& job,
                                             const std::vector<nlohmann::json>& saved);

}  // namespace strata
