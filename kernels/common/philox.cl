// Philox4x32-10 (Salmon, Moraes, Dror, Shaw, SC'11), written for any lane type:
// STRATA_ULANE is uint in scalar builds and uintN when a work-item carries N
// samples at once. Keys are the same for every lane, so they stay scalar.
// src/rng/philox.hpp is the host twin; tests run the Random123
// known-answer vectors through both.

#define STRATA_PHILOX_M0 0xD2511F53u
#define STRATA_PHILOX_M1 0xCD9E8D57u
#define STRATA_PHILOX_W0 0x9E3779B9u
#define STRATA_PHILOX_W1 0xBB67AE85u

// The round works on 64-bit lanes holding 32-bit words: a 32x32->64-bit
// product of zero-extended words is one vpmuludq per 8 lanes on x86, where a
// 32-bit mul_hi plus a 32-bit multiply costs several times that. The masks
// keep the upper halves known-zero so the compiler can prove it.
#define STRATA_WLANE STRATA_V(ulong)
STRATA_INLINE void strata_philox_round(STRATA_WLANE* c0, STRATA_WLANE* c1, STRATA_WLANE* c2,
                                       STRATA_WLANE* c3, ulong k0, ulong k1) {
  const STRATA_WLANE p0 = (STRATA_WLANE)STRATA_PHILOX_M0 * (*c0 & 0xffffffffUL);
  const STRATA_WLANE p1 = (STRATA_WLANE)STRATA_PHILOX_M1 * (*c2 & 0xffffffffUL);
  *c0 = (p1 >> 32) ^ *c1 ^ k0;
  *c1 = p1;
  *c2 = (p0 >> 32) ^ *c3 ^ k1;
  *c3 = p0;
}

// Ten rounds on 64-bit lanes, bumping the key by the Weyl constants between
// rounds. Only the low 32 bits of each lane are the word; the multiplies
// read nothing else, so the upper halves may hold anything in between.
STRATA_INLINE void strata_philox4x32_10_wide(STRATA_WLANE* c0, STRATA_WLANE* c1,
                                             STRATA_WLANE* c2, STRATA_WLANE* c3, uint k0,
                                             uint k1) {
#pragma unroll
  for (int r = 0; r < 10; ++r) {
    strata_philox_round(c0, c1, c2, c3, k0, k1);
    k0 += STRATA_PHILOX_W0;  // uint: the Weyl sums wrap mod 2^32
    k1 += STRATA_PHILOX_W1;
  }
}

// The same on 32-bit words.
STRATA_INLINE void strata_philox4x32_10(STRATA_ULANE* w0, STRATA_ULANE* w1, STRATA_ULANE* w2,
                                        STRATA_ULANE* w3, uint k0, uint k1) {
  STRATA_WLANE c0 = STRATA_CONVERT(ulong, *w0), c1 = STRATA_CONVERT(ulong, *w1);
  STRATA_WLANE c2 = STRATA_CONVERT(ulong, *w2), c3 = STRATA_CONVERT(ulong, *w3);
  strata_philox4x32_10_wide(&c0, &c1, &c2, &c3, k0, k1);
  *w0 = STRATA_CONVERT(uint, c0);
  *w1 = STRATA_CONVERT(uint, c1);
  *w2 = STRATA_CONVERT(uint, c2);
  *w3 = STRATA_CONVERT(uint, c3);
}
