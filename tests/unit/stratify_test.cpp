// The stratification plan of a batch.
#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "rng/grid.hpp"

namespace strata {
namespace {

TEST(Stratify, FillsAsManyAxesAsTheBatchCan) {
  const GridLayout L = plan_grid(1u << 20, 8);
  ASSERT_EQ(L.radix.size(), 8u);
  for (auto m : L.radix) EXPECT_TRUE(m == 5 || m == 6) << m;
  std::uint64_t prod = 1;
  for (auto m : L.radix) prod *= m;
  EXPECT_EQ(prod, L.cells);
  EXPECT_LE(L.cells, 1u << 20);
  EXPECT_EQ(L.cells, 972000u);  // 6^5 * 5^3, the largest such product <= 2^20
  EXPECT_EQ(L.per_cell, 1u);
  EXPECT_EQ(L.extra, (1u << 20) - 972000u);  // 76576 cells hold a second sample
}

TEST(Stratify, OneDimensionGetsOneCellPerSample) {
  const GridLayout L = plan_grid(1000, 1);
  ASSERT_EQ(L.radix.size(), 1u);
  EXPECT_EQ(L.radix[0], 1000u);
  EXPECT_EQ(L.per_cell, 1u);
}

TEST(Stratify, HighDimensionsStratifyLog2BatchAxes) {
  const GridLayout L = plan_grid(1u << 16, 100);
  EXPECT_EQ(L.radix.size(), 16u);
  for (auto m : L.radix) EXPECT_EQ(m, 2u);
  EXPECT_EQ(L.cells, 1u << 16);
}

TEST(Stratify, CellCountIsCappedAndCellsShareTheBatchEvenly) {
  const GridLayout L = plan_grid(std::uint64_t{1} << 30, 2);
  EXPECT_LE(L.cells, kMaxGridCells);
  EXPECT_EQ(L.radix[0], 4096u);
  EXPECT_EQ(L.per_cell, 64u);
  EXPECT_EQ(L.extra, 0u);
  EXPECT_EQ(cell_weight(L, std::uint64_t{1} << 30, 64), 1.0);
}

TEST(Stratify, AwkwardSizes) {
  for (std::uint64_t b : {2ull, 3ull, 7ull, 1000003ull}) {
    for (int d : {1, 2, 3, 9}) {
      const GridLayout L = plan_grid(b, d);
      EXPECT_GE(L.per_cell, 1u);
      EXPECT_EQ(L.per_cell * L.cells + L.extra, b);
      for (auto m : L.radix) EXPECT_GE(m, 2u);
    }
  }
  EXPECT_TRUE(plan_grid(1, 3).radix.empty());
}

// Every sample of a batch lies in a cell: sample j in cell j mod S, so the
// cells below `extra` hold per_cell + 1 samples and the others per_cell, and
// the weights make each cell's share of the batch mean its volume 1/S.
TEST(Stratify, EverySampleIsStratifiedAndEveryCellWeighsItsVolume) {
  for (std::uint64_t b : {2ull, 3ull, 7ull, 4095ull, 6250ull, 20011ull, 100000ull, 625000ull,
                          1000003ull, 1048576ull, (1ull << 24) + 12345ull}) {
    for (int d : {1, 2, 3, 4, 5, 8, 9, 30}) {
      const GridLayout L = plan_grid(b, d);
      SCOPED_TRACE(testing::Message() << "batch " << b << " dims " << d);
      ASSERT_GE(L.per_cell, 1u);
      EXPECT_LT(L.extra, L.cells);
      EXPECT_EQ(L.per_cell * L.cells + L.extra, b) << "samples outside every cell";
      // Cell c's samples, counted as the kernel places them (for batches
      // small enough to walk).
      if (b <= 200'000) {
        std::vector<std::uint64_t> in_cell(L.cells, 0);
        for (std::uint64_t j = 0; j < b; ++j) ++in_cell[j % L.cells];
        for (std::uint64_t c = 0; c < L.cells; ++c)
          ASSERT_EQ(in_cell[c], L.per_cell + (c < L.extra ? 1 : 0)) << "cell " << c;
      }
      // Each cell's samples, weighted, are 1/S of the batch's weight: the
      // batch mean of the weighted samples is sum_c mean_c / S.
      const double share_extra =
          static_cast<double>(L.per_cell + 1) * cell_weight(L, b, L.per_cell + 1) / b;
      const double share = static_cast<double>(L.per_cell) * cell_weight(L, b, L.per_cell) / b;
      const double vol = 1.0 / static_cast<double>(L.cells);
      if (L.extra > 0) EXPECT_NEAR(share_extra, vol, 1e-15 * vol);
      EXPECT_NEAR(share, vol, 1e-15 * vol);
      const double total = static_cast<double>(L.extra) * share_extra +
                           static_cast<double>(L.cells - L.extra) * share;
      EXPECT_NEAR(total, 1.0, 1e-12) << "the weights sum to the unit cube's volume";
    }
  }
}

TEST(Stratify, WeightsAreExactlyOneWhenTheGridDividesTheBatch) {
  for (const auto& [b, d] :
       {std::pair{4096ull, 2}, {1ull << 20, 2}, {1000ull, 1}, {1ull << 16, 100}}) {
    const GridLayout L = plan_grid(b, d);
    EXPECT_EQ(L.extra, 0u) << b << " " << d;
    EXPECT_EQ(cell_weight(L, b, L.per_cell), 1.0);
  }
}

}  // namespace
}  // namespace strata
