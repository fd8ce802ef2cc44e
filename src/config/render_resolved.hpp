#pragma once
// A render job's part of Job::resolved() and job_from_resolved(): every
// value that decides its pixels, and nothing that only schedules or shows
// them (spp_per_pass, reference, exposure, the scene file's name).
#include <nlohmann/json.hpp>

#include "strata/job.hpp"

namespace strata {

nlohmann::json render_resolved(const Job& job);
// Reads its meshes again from their files, and throws std::runtime_error
// when one is gone or no longer has the bytes the description hashed.
Job render_from_resolved(const nlohmann::json& r);

}  // namespace strata
