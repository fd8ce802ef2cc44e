#pragma once
// Turns an integrate job into OpenCL C: the numbers of kernels/common/shared.h, a few
// #defines, the embedded kernel files, and the user's integrand wrapped as
// `real strata_integrand(const real *x)` (or, with components,
// `void strata_integrand_k(const real *x, real *out)`) behind a #line directive, so
// compiler messages name the config file and the integrand's own lines. What
// varies between similar jobs (name, seed, bounds, parameter values) reaches
// the kernel as arguments, so a batch of such jobs compiles once.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "kernels/common/shared.h"
#include "strata/job.hpp"

namespace strata {

// Samples per work-item chunk: the unit the kernel reduces before the host
// merges. Fixed, so results never depend on how work-items are grouped;
// large enough that the host's merges cost nothing next to the sampling.
constexpr unsigned kChunk = STRATA_CHUNK;

// width 1: scalar work-items; 16 (single) or 8 (double): vector lanes.
// `positions`: point compiler messages at the config file's lines (for the
// build whose log the user sees); without, the source does not depend on
// where the integrand was written.
std::string integrate_source(const Job& job, int width, bool positions = false);

// The values the kernel reads from buffers rather than from its source:
// lower bounds, then widths (upper - lower) per axis, then the real
// parameters in name order; and the integer parameters.
struct JobData {
  std::vector<double> reals;
  std::vector<std::int64_t> ints;
};
// A grid job's (Grid) reals hold one such row per point, each with the
// point's values of the grid's parameters: the point's row starts at
// point * (size of one row).
JobData job_data(const Job& job);
// The reals of one row: 2 per axis and the real parameters.
std::size_t reals_per_point(const Job& job);
// Whether the kernel keeps the co-moments of every pair of components
// (covariance from the plain sampler, whose error is its samples' spread;
// the other samplers' covariance is their batch means').
bool integrate_cross(const Job& job);
// Doubles of one chunk's moments: K means, K M2, then with the co-moments
// those of the pairs (i, j), i < j, in the order (0,1), (0,2), .., (1,2), ...
std::size_t moments_per_chunk(const Job& job);
// True when the integrand text is a body (has a return statement) rather
// than a bare expression.
bool integrand_is_body(std::string_view text);

}  // namespace strata
