#pragma once
// vegas as a kind of its own: its batches are its iterations, each trained
// on the ones before, so it runs whole: it neither shards, resumes nor stops
// at a target.
#include <memory>

#include "cl/device.hpp"
#include "core/kind.hpp"
#include "integrate/integrator.hpp"

namespace strata {

std::unique_ptr<PreparedJob> make_vegas_job(Device& device, IntegrateBuild build,
                                            std::size_t work_group_size);

}  // namespace strata
