// The point sets of a render sample. Sample s of pixel p draws its
// uniforms in blocks of four: block 0 for the camera, blocks 1 + 2d and
// 2 + 2d for path vertex d (the BSDF's and the light sample's). Words 0 and
// 1 of a block are a 2D pair, words 2 and 3 two 1D uniforms. What a block
// holds is a pure function of (seed, stream, pixel, sample, block), so an
// image's bits do not depend on passes, work-groups, shards or resumes.
//
//  - independent: Philox4x32-10 of counter (pixel, sample, block, stream).
//  - stratified: the spp samples of a pixel cover a grid of spp cells in
//    every pair (nx by spp / nx, nx the largest divisor of spp up to its
//    square root) and spp slices in every 1D uniform; sample s takes cell
//    pi(s) for a permutation pi of its own per (pixel, block, word), jittered
//    within it by the independent uniforms.
//  - sobol: every pair is the first two dimensions of Sobol' (a (0,2)
//    sequence), the 1D uniforms its first, each with its sample index
//    shuffled and its digits scrambled (nested uniform scrambling), per
//    (pixel, block, word), by the hash of Burley, "Practical Hash-based Owen
//    Scrambling" (JCGT 2020). Shuffling keeps aligned runs of 2^k samples
//    aligned, so every pass of a power-of-two spp is a scrambled net.

// The seeds of a (pixel, block)'s permutations and scrambles: a Philox
// block of its own, out of reach of any sample's counter.
#define STRATA_RENDER_SEED_COUNTER 0xFFFFFFFFu

STRATA_INLINE uint4 strata_render_block(uint pixel, uint sample, uint block, uint stream, uint k0,
                                        uint k1) {
  uint w0 = pixel, w1 = sample, w2 = block, w3 = stream;
  strata_philox4x32_10(&w0, &w1, &w2, &w3, k0, k1);
  return (uint4)(w0, w1, w2, w3);
}

// In (0, 1): the middles of the 2^24 steps of a word's top 24 bits.
STRATA_INLINE float strata_render_u01(uint w) { return (float)(w >> 8) * 0x1p-24f + 0x1p-25f; }

// A permutation of [0, n) picked by `seed`: a bijection of [0, 2^k) (odd
// multiplications, xor-shifts and additions, each invertible modulo 2^k)
// walked until it lands below n.
STRATA_INLINE uint strata_permute(uint i, uint n, uint seed) {
  if (n <= 1) return 0;
  uint mask = n - 1;
  mask |= mask >> 1;
  mask |= mask >> 2;
  mask |= mask >> 4;
  mask |= mask >> 8;
  mask |= mask >> 16;
  const uint shift = (32 - clz(mask)) / 2 + 1;
  const uint m1 = (seed | 1u) * 0x9E3779B9u | 1u, m2 = (seed ^ 0x85EBCA6Bu) * 0xC2B2AE35u | 1u;
  do {
    i = (i + seed) & mask;
    i ^= i >> shift;
    i = (i * m1) & mask;
    i ^= (i >> shift) ^ (seed >> 16 & mask);
    i = (i * m2) & mask;
    i ^= i >> shift;
  } while (i >= n);
  return i;
}

STRATA_INLINE uint strata_reverse_bits(uint x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

// Burley (2020): an Owen scramble of the digits of x, most significant
// first, as a Laine-Karras permutation of its reversed bits.
STRATA_INLINE uint strata_owen(uint x, uint seed) {
  x = strata_reverse_bits(x);
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return strata_reverse_bits(x);
}

// The first two dimensions of Sobol' as 32-bit fractions: the van der
// Corput sequence, and the sequence of the Pascal matrix modulo 2.
STRATA_INLINE uint strata_sobol_dim1(uint i) {
  uint v = 0x80000000u, y = 0;
  for (; i; i >>= 1, v ^= v >> 1)
    if (i & 1u) y ^= v;
  return y;
}

// The two largest-divisor sides of a grid of n cells: nx <= sqrt(n).
STRATA_INLINE uint strata_grid_side(uint n) {
  uint nx = (uint)sqrt((float)n);
  while (nx > 1 && n % nx) --nx;
  return max(nx, 1u);
}

// The four uniforms of a block, by the job's sampler.
STRATA_INLINE float4 strata_render_uniforms(int sampler, uint pixel, uint sample, uint spp,
                                            uint block, uint stream, uint k0, uint k1) {
  const uint4 w = strata_render_block(pixel, sample, block, stream, k0, k1);
  if (sampler == STRATA_SAMPLER_PLAIN)
    return (float4)(strata_render_u01(w.x), strata_render_u01(w.y), strata_render_u01(w.z),
                    strata_render_u01(w.w));
  const uint4 seed = strata_render_block(pixel, STRATA_RENDER_SEED_COUNTER, block, stream, k0, k1);
  if (sampler == STRATA_SAMPLER_STRATIFIED) {
    const float inv = 1.0f / (float)spp;
    const uint nx = strata_grid_side(spp), ny = spp / nx;
    const uint cell = strata_permute(sample % spp, spp, seed.x);
    const float x = ((float)(cell % nx) + strata_render_u01(w.x)) / (float)nx;
    const float y = ((float)(cell / nx) + strata_render_u01(w.y)) / (float)ny;
    const float a = ((float)strata_permute(sample % spp, spp, seed.z) + strata_render_u01(w.z)) * inv;
    const float b = ((float)strata_permute(sample % spp, spp, seed.w) + strata_render_u01(w.w)) * inv;
    return (float4)(min(x, 0x1.fffffep-1f), min(y, 0x1.fffffep-1f), min(a, 0x1.fffffep-1f),
                    min(b, 0x1.fffffep-1f));
  }
  // Sobol': the index shuffle is an Owen scramble of the index itself.
  const uint i = strata_owen(sample, seed.x ^ 0xA511E9B3u);
  const uint x = strata_owen(strata_reverse_bits(i), seed.x);
  const uint y = strata_owen(strata_sobol_dim1(i), seed.y);
  const uint a = strata_owen(strata_reverse_bits(strata_owen(sample, seed.z ^ 0x63D83595u)), seed.z);
  const uint b = strata_owen(strata_reverse_bits(strata_owen(sample, seed.w ^ 0x2F9BE6CCu)), seed.w);
  return (float4)(strata_render_u01(x), strata_render_u01(y), strata_render_u01(a),
                  strata_render_u01(b));
}
