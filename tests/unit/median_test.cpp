// The median of positive figures: what is not positive and finite is left out.
#include <gtest/gtest.h>

#include <cmath>

#include "core/median.hpp"

namespace strata {
namespace {

TEST(Median, OfThePositiveFiguresAlone) {
  EXPECT_EQ(median_of_positive({3, 1, 2}), 2);
  EXPECT_EQ(median_of_positive({4, 1, 3, 2}), 2.5);
  // A constant's error of 0 and a figure never measured are no figures.
  EXPECT_EQ(median_of_positive({0, 1, 3, NAN}), 2);
  EXPECT_EQ(median_of_positive({-1, INFINITY, 5}), 5);
  EXPECT_TRUE(std::isnan(median_of_positive({0, NAN})));
  EXPECT_TRUE(std::isnan(median_of_positive({})));
}

}  // namespace
}  // namespace strata
