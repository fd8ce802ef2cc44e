// Philox4x32-10 (Salmon, Moraes, Dror, Shaw, SC'11), written for any lane type:
// STRATA_ULANE is uint in scalar builds and uintN when a work-item carries N
// samples at once. Keys are the same for every lane, so they stay scalar.
// include/strata/philox.hpp is the host twin; tests run the Random123
// known-answer vectors through both.
//
// always_inline matters: without it PoCL keeps this as a call and the
// vectorizer gives up on the whole sample loop.
#define STRATA_INLINE inline __attribute__((always_inline))

#define STRATA_PHILOX_M0 0xD2511F53u
#define STRATA_PHILOX_M1 0xCD9E8D57u
#define STRATA_PHILOX_W0 0x9E3779B9u
#define STRATA_PHILOX_W1 0xBB67AE85u

STRATA_INLINE void strata_philox_round(STRATA_ULANE* c0, STRATA_ULANE* c1, STRATA_ULANE* c2,
                                       STRATA_ULANE* c3, uint k0, uint k1) {
  const STRATA_ULANE hi0 = mul_hi((STRATA_ULANE)STRATA_PHILOX_M0, *c0);
  const STRATA_ULANE lo0 = (STRATA_ULANE)STRATA_PHILOX_M0 * *c0;
  const STRATA_ULANE hi1 = mul_hi((STRATA_ULANE)STRATA_PHILOX_M1, *c2);
  const STRATA_ULANE lo1 = (STRATA_ULANE)STRATA_PHILOX_M1 * *c2;
  const STRATA_ULANE n0 = hi1 ^ *c1 ^ k0;
  const STRATA_ULANE n2 = hi0 ^ *c3 ^ k1;
  *c0 = n0;
  *c1 = lo1;
  *c2 = n2;
  *c3 = lo0;
}

// Ten rounds, bumping the key by the Weyl constants between rounds.
STRATA_INLINE void strata_philox4x32_10(STRATA_ULANE* c0, STRATA_ULANE* c1, STRATA_ULANE* c2,
                                        STRATA_ULANE* c3, uint k0, uint k1) {
#pragma unroll
  for (int r = 0; r < 10; ++r) {
    strata_philox_round(c0, c1, c2, c3, k0, k1);
    k0 += STRATA_PHILOX_W0;
    k1 += STRATA_PHILOX_W1;
  }
}
