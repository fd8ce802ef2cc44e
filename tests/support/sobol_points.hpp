#pragma once
// Sobol' points drawn on the host as the kernel draws them, for the tests
// that check the library's tables and the device against each other.
#include <cstdint>

#include "rng/sobol.hpp"

namespace strata::test {

// The unscrambled point j, coordinate d, as a 32-bit fraction.
inline std::uint32_t sobol_point(int d, std::uint32_t j) {
  const SobolDirections& v = sobol_directions().at(static_cast<std::size_t>(d));
  std::uint32_t x = 0;
  for (int k = 0; j; ++k, j >>= 1)
    if (j & 1) x ^= v[k];
  return x;
}

// Point j of a scrambled batch from sobol_scramble's words for coordinate d,
// as kernels/integrate.cl draws it.
inline std::uint32_t sobol_scrambled_point(const std::uint32_t* words, int bits, std::uint32_t j) {
  std::uint32_t x = words[bits];
  for (int k = 0; k < bits; ++k)
    if ((j >> k) & 1) x ^= words[k];
  return x;
}

}  // namespace strata::test
