#pragma once
// Sweeps of render jobs over spp: at each point the image's mean relative
// variance, the plain mean of its pixels' variance and, with a reference,
// its RMSE against it (render/image_figures.hpp), with the sampling time
// to reach the point, and the slopes of those against spp (-1 for the
// variances, -1/2 for the RMSE). run/sweep.cpp hands a render's plan here.
//
// Independent and sobol samples of a pixel do not depend on spp, so one
// run to the largest spp, with a pass boundary at every point, holds every
// point: its image is snapshot there, with exactly the bits of
// `strata run --spp N`. Stratified points are their own runs.
#include <filesystem>
#include <string>
#include <vector>

#include "run/sweep.hpp"

namespace strata {

// Checks a render's plan: its samplers, and its reference (read into
// plan.reference; refused when it cannot be read or has another size than
// the image, naming the file). False, and why, when it cannot be swept.
bool check_render_plan(Plan& plan, std::string* why);

// One sampler's points, as run_points (pj built for the plan's largest spp).
void run_render_points(PreparedJob& pj, const Plan& plan, Sampler s, const Progress& progress,
                       std::vector<Point>& pts);

// <out>/<name>.sweep.{csv,json,svg} of a render sweep.
WrittenSweep write_render_sweep(const std::filesystem::path& out_dir, const Plan& plan,
                                const std::vector<Point>& pts, const std::string& device);

}  // namespace strata
