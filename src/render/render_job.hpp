#pragma once
// The render kind: an image by path tracing, its batches passes of
// spp_per_pass samples over every pixel. Each pixel's samples are merged
// one at a time, in order, into its running moments on the device, so the
// image's bits depend on its seed and spp alone: not on the passes, the
// work-group size, resumes or shards.
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "cl/device.hpp"
#include "cl/program_cache.hpp"
#include "core/kind.hpp"

namespace strata {

// How the kernel meets the scene's surfaces: every patch and box against
// each ray, or through the BVH. ByScene picks by the scene's size, and is
// what every run uses; the others are for tests that compare the two.
enum class SurfaceQueries { ByScene, BruteForce, Bvh };

// Builds the render kernel (through the cache) and lays the scene out for
// it; throws BuildError when the kernel does not compile.
std::unique_ptr<PreparedJob> prepare_render(Device& device, ProgramCache& cache, const Job& job,
                                            std::size_t work_group_size,
                                            SurfaceQueries queries = SurfaceQueries::ByScene);

// Device-free: the reduction a render's passes merge into (every pixel's
// state), and the result of one.
std::unique_ptr<Reduction> render_reduction(const Job& job);
Result render_result(const Job& job, const Reduction& r);
// The whole image's reduction from its shards' saved ones, in shard order;
// throws std::runtime_error unless they tile the image.
std::unique_ptr<Reduction> render_join(const Job& job, const std::vector<nlohmann::json>& saved);

// The render kernel's source (for `strata check` and the cache).
std::string render_source();

}  // namespace strata
