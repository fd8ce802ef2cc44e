#pragma once
// The stratification of one batch: a grid over as many axes as the batch
// can fill (at least 2 cells per axis, at most 2^24 cells in all), with
// per-axis cell counts that differ by at most one. Sample j of the batch
// falls in cell j mod S while j < n*S (n = floor(batch / S) samples per
// cell); the remaining batch - n*S samples are drawn uniformly over the whole
// domain. Every cell holds the same number of samples, so the plain batch
// mean stays unbiased and the kernel needs no weights.
#include <cstdint>
#include <vector>

namespace strata {

constexpr std::uint64_t kMaxGridCells = std::uint64_t{1} << 24;

struct GridLayout {
  std::vector<std::uint32_t> radix;  // cells per stratified axis; axes = radix.size()
  std::uint64_t cells = 1;           // product of radix
  std::uint64_t per_cell = 0;        // n
  std::uint64_t stratified = 0;      // n * cells
};

GridLayout plan_grid(std::uint64_t batch, int dims);

}  // namespace strata
