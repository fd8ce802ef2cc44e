#pragma once
// Philox words to uniforms in the open interval (0, 1), on the host as
// kernels/common/uniforms.cl draws them: for the tests that check the
// device's draws against the host's.
#include <cstdint>

namespace strata::test {

// 23 random bits to a float in the open interval (0, 1): the midpoints
// (k + 1/2) 2^-23. (With 24 bits the top midpoint 1 - 2^-25 rounds to 1.)
inline float u01_open_float(std::uint32_t w) {
  return static_cast<float>(w >> 9) * 0x1p-23f + 0x1p-24f;
}
// 52 random bits (26 from each word) to a double in the open interval (0, 1),
// the midpoints (k + 1/2) 2^-52, for the same reason.
inline double u01_open_double(std::uint32_t a, std::uint32_t b) {
  return static_cast<double>(a >> 6) * 0x1p-26 + static_cast<double>(b >> 6) * 0x1p-52 + 0x1p-53;
}

}  // namespace strata::test
