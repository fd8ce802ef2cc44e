// The reducer's 95% interval: quantiles of Student's t against the tables.
#include "core/reducer.hpp"

#include <gtest/gtest.h>

namespace strata {
namespace {

TEST(Reducer, StudentQuantiles) {
  // Reference values of the 97.5% quantile of Student's t (standard tables).
  EXPECT_NEAR(t975(1), 12.7062, 1e-4);
  EXPECT_NEAR(t975(2), 4.3027, 1e-4);
  EXPECT_NEAR(t975(3), 3.1824, 2e-3);
  EXPECT_NEAR(t975(5), 2.5706, 1e-3);
  EXPECT_NEAR(t975(10), 2.2281, 1e-4);
  EXPECT_NEAR(t975(31), 2.0395, 1e-4);
  EXPECT_NEAR(t975(1e9), 1.959964, 1e-6);
}

}  // namespace
}  // namespace strata
