#include "rng/grid.hpp"

#include <algorithm>

namespace strata {

GridLayout plan_grid(std::uint64_t batch, int dims) {
  GridLayout L;
  const std::uint64_t cap = std::min(batch, kMaxGridCells);
  if (cap < 2 || dims < 1) {
    L.per_cell = batch;  // one cell: the whole domain
    return L;
  }
  // Axes: as many as can each have two cells.
  int axes = 0;
  while (axes < dims && (std::uint64_t{1} << (axes + 1)) <= cap) ++axes;
  // The largest m with m^axes <= cap, then raise axes to m + 1 one at a time
  // while the product still fits, so the cells are as fine as the batch
  // allows and nearly cubic.
  auto pow_fits = [&](std::uint64_t m) {
    std::uint64_t p = 1;
    for (int a = 0; a < axes; ++a) {
      if (p > cap / m) return false;
      p *= m;
    }
    return true;
  };
  std::uint64_t m = 2;
  while (pow_fits(m + 1)) ++m;
  L.radix.assign(static_cast<std::size_t>(axes), static_cast<std::uint32_t>(m));
  std::uint64_t prod = 1;
  for (int a = 0; a < axes; ++a) prod *= m;
  for (int a = 0; a < axes; ++a) {
    if (prod / m * (m + 1) > cap) break;
    prod = prod / m * (m + 1);
    L.radix[static_cast<std::size_t>(a)] = static_cast<std::uint32_t>(m + 1);
  }
  L.cells = prod;
  L.per_cell = batch / prod;
  L.extra = batch - L.per_cell * prod;
  return L;
}

double cell_weight(const GridLayout& L, std::uint64_t batch, std::uint64_t in_cell) {
  if (L.extra == 0) return 1.0;  // exactly: the grid divides the batch
  return static_cast<double>(batch) /
         (static_cast<double>(L.cells) * static_cast<double>(in_cell));
}

}  // namespace strata
