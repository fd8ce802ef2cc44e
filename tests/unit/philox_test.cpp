// Philox4x32-10 on the host against the known-answer vectors published with
// Random123 (philox_kat.hpp), and the uniforms it gives.
#include "rng/philox.hpp"

#include <gtest/gtest.h>

#include "philox_kat.hpp"
#include "uniforms.hpp"

namespace strata {
namespace {

using test::u01_open_double;
using test::u01_open_float;

using test::kKat;

TEST(Philox, HostKnownAnswers) {
  for (const auto& k : kKat) EXPECT_EQ(philox4x32_10(k.ctr, k.key), k.out);
}

TEST(Philox, HostIsConstexpr) {
  static_assert(philox4x32_10({0, 0, 0, 0}, {0, 0})[0] == 0x6627e8d5u);
}

TEST(Philox, UniformsAreInsideTheOpenInterval) {
  EXPECT_GT(u01_open_float(0), 0.0f);
  EXPECT_LT(u01_open_float(0xffffffffu), 1.0f);
  EXPECT_GT(u01_open_double(0, 0), 0.0);
  EXPECT_LT(u01_open_double(0xffffffffu, 0xffffffffu), 1.0);
}

}  // namespace
}  // namespace strata
