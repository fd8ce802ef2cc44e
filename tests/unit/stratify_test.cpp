// The stratification plan of a batch.
#include "rng/grid.hpp"

#include <gtest/gtest.h>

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
  EXPECT_EQ(L.stratified, L.cells);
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
  EXPECT_EQ(L.stratified, std::uint64_t{1} << 30);
}

TEST(Stratify, AwkwardSizes) {
  for (std::uint64_t b : {2ull, 3ull, 7ull, 1000003ull}) {
    for (int d : {1, 2, 3, 9}) {
      const GridLayout L = plan_grid(b, d);
      EXPECT_GE(L.per_cell, 1u);
      EXPECT_LE(L.stratified, b);
      EXPECT_GT(L.stratified * 2, b) << "most of the batch is stratified";
      for (auto m : L.radix) EXPECT_GE(m, 2u);
    }
  }
  EXPECT_TRUE(plan_grid(1, 3).radix.empty());
}

}  // namespace
}  // namespace strata
