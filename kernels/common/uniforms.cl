// Uniforms in (0, 1) from Philox (common/philox.cl): the points of the unit
// cube that samples start from. Defined by the host before this file:
// STRATA_UDIMS, the uniforms of one point.

// Random words to uniforms in the open interval (0, 1), as the midpoints
// (k + 1/2) 2^-b: b = 23 bits of one word in single precision, b = 52 bits
// of two words in double (one bit fewer than the mantissa, so the top
// midpoint does not round up to 1). Same as the tests' host copy (tests/support/uniforms.hpp).
#if STRATA_DOUBLE
#define STRATA_DIMS_PER_BLOCK 2
STRATA_INLINE real strata_u01(STRATA_ULANE a, STRATA_ULANE b) {
  return STRATA_CONVERT(double, a >> 6) * 0x1p-26 + STRATA_CONVERT(double, b >> 6) * 0x1p-52 +
         0x1p-53;
}
#define STRATA_ONE_BELOW 0x1.fffffffffffffp-1
#else
#define STRATA_DIMS_PER_BLOCK 4
STRATA_INLINE real strata_u01(STRATA_ULANE a) {
  return STRATA_CONVERT(float, a >> 9) * 0x1p-23f + 0x1p-24f;
}
#define STRATA_ONE_BELOW 0x1.fffffep-1f
#endif
#define STRATA_BLOCKS ((STRATA_UDIMS + STRATA_DIMS_PER_BLOCK - 1) / STRATA_DIMS_PER_BLOCK)

// The uniforms of one sample are Philox(counter = (index lo, index hi, block,
// stream), key = seed): a pure function of the global sample index. The
// counter words live in 64-bit lanes, as the rounds want them.
// `base` is added to the block word: 0 for a sample's own point; other
// draws of the same sample (rejection's later candidates) set high bits.
STRATA_INLINE void strata_uniforms_at(real* x, STRATA_WLANE index, uint k0, uint k1, uint stream,
                                      uint base) {
#if STRATA_UDIMS <= 64
#pragma unroll
#endif
  for (int b = 0; b < STRATA_BLOCKS; ++b) {
    STRATA_WLANE c0 = index & 0xffffffffUL, c1 = index >> 32;
    STRATA_WLANE c2 = (STRATA_WLANE)((ulong)(base + b)), c3 = (STRATA_WLANE)((ulong)stream);
    strata_philox4x32_10_wide(&c0, &c1, &c2, &c3, k0, k1);
    const STRATA_ULANE w0 = STRATA_CONVERT(uint, c0), w1 = STRATA_CONVERT(uint, c1);
    const STRATA_ULANE w2 = STRATA_CONVERT(uint, c2), w3 = STRATA_CONVERT(uint, c3);
#if STRATA_DOUBLE
    x[2 * b] = strata_u01(w0, w1);
    if (2 * b + 1 < STRATA_UDIMS) x[2 * b + 1] = strata_u01(w2, w3);
#else
    x[4 * b] = strata_u01(w0);
    if (4 * b + 1 < STRATA_UDIMS) x[4 * b + 1] = strata_u01(w1);
    if (4 * b + 2 < STRATA_UDIMS) x[4 * b + 2] = strata_u01(w2);
    if (4 * b + 3 < STRATA_UDIMS) x[4 * b + 3] = strata_u01(w3);
#endif
  }
}

STRATA_INLINE void strata_uniforms(real* x, STRATA_WLANE index, uint k0, uint k1, uint stream) {
  strata_uniforms_at(x, index, k0, k1, stream, 0);
}

// Uniforms of 32 bits each, four to a Philox block in either precision (in
// double, half the blocks of strata_uniforms): for vegas, where they place
// a sample in its hypercube to 2^-32 of the hypercube's width, far below
// any integrand's scale. In (0, 1), the middles of the 2^32 steps.
STRATA_INLINE void strata_uniforms32(real* x, STRATA_WLANE index, uint k0, uint k1, uint stream) {
#if !STRATA_DOUBLE
  strata_uniforms(x, index, k0, k1, stream);
#else
#if STRATA_UDIMS <= 64
#pragma unroll
#endif
  for (int b = 0; b < (STRATA_UDIMS + 3) / 4; ++b) {
    STRATA_WLANE c0 = index & 0xffffffffUL, c1 = index >> 32;
    STRATA_WLANE c2 = (STRATA_WLANE)((ulong)b), c3 = (STRATA_WLANE)((ulong)stream);
    strata_philox4x32_10_wide(&c0, &c1, &c2, &c3, k0, k1);
    const STRATA_WLANE w[4] = {c0, c1, c2, c3};
    for (int j = 0; j < 4; ++j)
      if (4 * b + j < STRATA_UDIMS)
        x[4 * b + j] = STRATA_CONVERT(double, STRATA_CONVERT(uint, w[j])) * 0x1p-32 + 0x1p-33;
  }
#endif
}

// One uniform of the sample at `index`, from Philox block word `block` (the
// first word in single precision, the first two in double): for draws that
// need a single number, such as rejection's acceptance test.
STRATA_INLINE real strata_uniform_at(STRATA_WLANE index, uint k0, uint k1, uint stream,
                                     uint block) {
  STRATA_WLANE c0 = index & 0xffffffffUL, c1 = index >> 32;
  STRATA_WLANE w2 = (STRATA_WLANE)((ulong)block), w3 = (STRATA_WLANE)((ulong)stream);
  strata_philox4x32_10_wide(&c0, &c1, &w2, &w3, k0, k1);
#if STRATA_DOUBLE
  return strata_u01(STRATA_CONVERT(uint, c0), STRATA_CONVERT(uint, c1));
#else
  return strata_u01(STRATA_CONVERT(uint, c0));
#endif
}
