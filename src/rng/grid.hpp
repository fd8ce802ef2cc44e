#pragma once
// The stratification of one batch: a grid over as many axes as the batch
// can fill (at least 2 cells per axis, at most 2^24 cells in all), with
// per-axis cell counts that differ by at most one. Sample j of the batch
// falls in cell j mod S, so with n = floor(batch / S) and r = batch - n*S,
// cells 0 .. r-1 hold n + 1 samples and the others n: every sample is
// stratified. The batch estimate is sum_c mean_c / S (each cell's mean
// weighted by its volume 1/S), which stays unbiased however the samples are
// shared out; the kernel gets there by scaling each sample by its cell's
// weight (cell_weight) and taking the plain mean of the scaled values. When
// S divides the batch (r = 0) every weight is exactly 1.
#include <cstdint>
#include <vector>

namespace strata {

constexpr std::uint64_t kMaxGridCells = std::uint64_t{1} << 24;

struct GridLayout {
  std::vector<std::uint32_t> radix;  // cells per stratified axis; axes = radix.size()
  std::uint64_t cells = 1;           // S: product of radix
  std::uint64_t per_cell = 0;        // n: the samples of every cell from r on
  std::uint64_t extra = 0;           // r: cells 0 .. r-1 hold n + 1 samples
};

GridLayout plan_grid(std::uint64_t batch, int dims);

// The factor that scales the samples of a cell with `in_cell` samples
// (per_cell or per_cell + 1) so that the plain mean of a batch's scaled
// samples is the volume-weighted mean of its cells' means:
// batch / (cells * in_cell).
double cell_weight(const GridLayout& L, std::uint64_t batch, std::uint64_t in_cell);

}  // namespace strata
