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
//
// Written on lanes (common/lanes.cl): pixel, sample and block are
// STRATA_ULANE, one path per lane, and a lane's uniforms are those of the
// scalar build for the same (pixel, sample, block), word for word. The
// sample is below spp in every call the kernels make.

// The seeds of a (pixel, block)'s permutations and scrambles: a Philox
// block of its own, out of reach of any sample's counter.
#define STRATA_RENDER_SEED_COUNTER 0xFFFFFFFFu

typedef struct {
  STRATA_ULANE x, y, z, w;
} StrataWords4;

typedef struct {
  STRATA_FLANE x, y, z, w;
} StrataUniforms4;

STRATA_INLINE StrataWords4 strata_render_block(STRATA_ULANE pixel, STRATA_ULANE sample,
                                               STRATA_ULANE block, uint stream, uint k0, uint k1) {
  StrataWords4 r;
  r.x = pixel;
  r.y = sample;
  r.z = block;
  r.w = (STRATA_ULANE)stream;
  strata_philox4x32_10(&r.x, &r.y, &r.z, &r.w, k0, k1);
  return r;
}

// In (0, 1): the middles of the 2^24 steps of a word's top 24 bits.
STRATA_INLINE STRATA_FLANE strata_render_u01(STRATA_ULANE w) {
  return STRATA_CONVERT(float, w >> 8) * 0x1p-24f + 0x1p-25f;
}

// The bit mask of the smallest power of two at or above n, less one.
STRATA_INLINE uint strata_cover_mask(uint n) {
  uint mask = n - 1;
  mask |= mask >> 1;
  mask |= mask >> 2;
  mask |= mask >> 4;
  mask |= mask >> 8;
  mask |= mask >> 16;
  return mask;
}

// A permutation of [0, n) picked by `seed`: a bijection of [0, 2^k) (odd
// multiplications, xor-shifts and additions, each invertible modulo 2^k)
// walked until it lands below n. A lane's walk stops on its own first value
// below n; i must be below n (a cycle of the bijection may lie wholly at or
// above it).
STRATA_INLINE STRATA_ULANE strata_permute(STRATA_ULANE i, uint n, STRATA_ULANE seed) {
  if (n <= 1) return (STRATA_ULANE)0;
  const uint mask = strata_cover_mask(n);
  const uint shift = (32 - clz(mask)) / 2 + 1;
  const STRATA_ULANE m1 = (seed | 1u) * 0x9E3779B9u | 1u;
  const STRATA_ULANE m2 = (seed ^ 0x85EBCA6Bu) * 0xC2B2AE35u | 1u;
  const STRATA_ULANE add = seed >> 16 & mask;
  STRATA_ILANE walking = (STRATA_ILANE)-1;
  do {
    STRATA_ULANE j = (i + seed) & mask;
    j ^= j >> shift;
    j = (j * m1) & mask;
    j ^= (j >> shift) ^ add;
    j = (j * m2) & mask;
    j ^= j >> shift;
    i = select(i, j, STRATA_AS(uint, walking));
    walking = STRATA_MASK(i >= n);
  } while (STRATA_ANY(walking));
  return i;
}

STRATA_INLINE STRATA_ULANE strata_reverse_bits(STRATA_ULANE x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

// Burley (2020): an Owen scramble of the digits of x, most significant
// first, as a Laine-Karras permutation of its reversed bits.
STRATA_INLINE STRATA_ULANE strata_owen(STRATA_ULANE x, STRATA_ULANE seed) {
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
STRATA_INLINE STRATA_ULANE strata_sobol_dim1(STRATA_ULANE i) {
  uint v = 0x80000000u;
  STRATA_ULANE y = (STRATA_ULANE)0;
  for (; STRATA_ANY(i != 0); i >>= 1, v ^= v >> 1)
    y ^= select((STRATA_ULANE)0, (STRATA_ULANE)v, STRATA_AS(uint, STRATA_MASK((i & 1u) != 0)));
  return y;
}

// The two largest-divisor sides of a grid of n cells: nx <= sqrt(n).
STRATA_INLINE uint strata_grid_side(uint n) {
  uint nx = (uint)sqrt((float)n);
  while (nx > 1 && n % nx) --nx;
  return max(nx, 1u);
}

// a / b for a grid's cell a and side b, rounded down. Lanes have no integer
// division, so it is a double's: correctly rounded, it is exact where b
// divides a, and a quotient that is not an integer lies at least 1 / b
// below the next one, far beyond the rounding of a value below 2^32.
STRATA_INLINE STRATA_ULANE strata_cell_row(STRATA_ULANE a, uint b) {
#if STRATA_WIDTH == 1
  return a / b;
#else
  return STRATA_CONVERT(uint, STRATA_CONVERT(double, a) / (double)b);
#endif
}

// The seed words of a (pixel, block).
STRATA_INLINE StrataWords4 strata_render_seeds(STRATA_ULANE pixel, STRATA_ULANE block, uint stream,
                                               uint k0, uint k1) {
  return strata_render_block(pixel, (STRATA_ULANE)STRATA_RENDER_SEED_COUNTER, block, stream, k0,
                             k1);
}

// The four uniforms of a sample's block from its words w and, for
// stratified and Sobol' points, its (pixel, block)'s seed words.
STRATA_INLINE StrataUniforms4 strata_render_points(int sampler, StrataWords4 w, StrataWords4 seed,
                                                   STRATA_ULANE sample, uint spp) {
  StrataUniforms4 u;
  if (sampler == STRATA_SAMPLER_PLAIN) {
    u.x = strata_render_u01(w.x);
    u.y = strata_render_u01(w.y);
    u.z = strata_render_u01(w.z);
    u.w = strata_render_u01(w.w);
    return u;
  }
  if (sampler == STRATA_SAMPLER_STRATIFIED) {
    const float inv = 1.0f / (float)spp;
    const uint nx = strata_grid_side(spp), ny = spp / nx;
    const STRATA_ULANE cell = strata_permute(sample, spp, seed.x);
    const STRATA_ULANE row = strata_cell_row(cell, nx);
    const STRATA_FLANE x =
        (STRATA_CONVERT(float, cell - row * nx) + strata_render_u01(w.x)) / (float)nx;
    const STRATA_FLANE y = (STRATA_CONVERT(float, row) + strata_render_u01(w.y)) / (float)ny;
    const STRATA_FLANE a =
        (STRATA_CONVERT(float, strata_permute(sample, spp, seed.z)) + strata_render_u01(w.z)) * inv;
    const STRATA_FLANE b =
        (STRATA_CONVERT(float, strata_permute(sample, spp, seed.w)) + strata_render_u01(w.w)) * inv;
    u.x = fmin(x, 0x1.fffffep-1f);
    u.y = fmin(y, 0x1.fffffep-1f);
    u.z = fmin(a, 0x1.fffffep-1f);
    u.w = fmin(b, 0x1.fffffep-1f);
    return u;
  }
  // Sobol': the index shuffle is an Owen scramble of the index itself.
  const STRATA_ULANE i = strata_owen(sample, seed.x ^ 0xA511E9B3u);
  u.x = strata_render_u01(strata_owen(strata_reverse_bits(i), seed.x));
  u.y = strata_render_u01(strata_owen(strata_sobol_dim1(i), seed.y));
  u.z = strata_render_u01(
      strata_owen(strata_reverse_bits(strata_owen(sample, seed.z ^ 0x63D83595u)), seed.z));
  u.w = strata_render_u01(
      strata_owen(strata_reverse_bits(strata_owen(sample, seed.w ^ 0x2F9BE6CCu)), seed.w));
  return u;
}

// The four uniforms of a block, by the job's sampler.
STRATA_INLINE StrataUniforms4 strata_render_uniforms(int sampler, STRATA_ULANE pixel,
                                                     STRATA_ULANE sample, uint spp,
                                                     STRATA_ULANE block, uint stream, uint k0,
                                                     uint k1) {
  const StrataWords4 w = strata_render_block(pixel, sample, block, stream, k0, k1);
  const StrataWords4 seed =
      sampler == STRATA_SAMPLER_PLAIN ? w : strata_render_seeds(pixel, block, stream, k0, k1);
  return strata_render_points(sampler, w, seed, sample, spp);
}

// The seed words of the first blocks (up to STRATA_SEED_BLOCKS) of each
// lane's pixel, which all of the pixel's samples share: drawn once for a
// run of samples rather than at every vertex of every path.
#define STRATA_SEED_BLOCKS 16
typedef struct {
  uint words[4][STRATA_SEED_BLOCKS][STRATA_WIDTH];
  uint blocks;  // how many are drawn: none for independent points
} StrataSeedCache;

STRATA_INLINE void strata_render_fill_seeds(StrataSeedCache* c, uint blocks, STRATA_ULANE pixel,
                                            uint stream, uint k0, uint k1) {
  c->blocks = blocks;
  for (uint b = 0; b < blocks; ++b) {
    const StrataWords4 w = strata_render_seeds(pixel, (STRATA_ULANE)b, stream, k0, k1);
    STRATA_STORE(w.x, c->words[0][b]);
    STRATA_STORE(w.y, c->words[1][b]);
    STRATA_STORE(w.z, c->words[2][b]);
    STRATA_STORE(w.w, c->words[3][b]);
  }
}

// strata_render_uniforms, with the seeds from the cache where it has them:
// the same words.
STRATA_INLINE StrataUniforms4 strata_render_cached_uniforms(int sampler, const StrataSeedCache* c,
                                                            STRATA_ULANE pixel,
                                                            STRATA_ULANE sample, uint spp,
                                                            STRATA_ULANE block, uint stream,
                                                            uint k0, uint k1) {
  const StrataWords4 w = strata_render_block(pixel, sample, block, stream, k0, k1);
  StrataWords4 seed = w;
  if (sampler != STRATA_SAMPLER_PLAIN) {
    const STRATA_ILANE cached = STRATA_MASK(block < c->blocks);
    if (c->blocks > 0) {
      const STRATA_ILANE at =
          STRATA_AS(int, min(block, c->blocks - 1)) * STRATA_WIDTH + STRATA_AS(int, STRATA_IOTA);
      seed.x = STRATA_GATHER_AS(STRATA_ULANE, &c->words[0][0][0], at);
      seed.y = STRATA_GATHER_AS(STRATA_ULANE, &c->words[1][0][0], at);
      seed.z = STRATA_GATHER_AS(STRATA_ULANE, &c->words[2][0][0], at);
      seed.w = STRATA_GATHER_AS(STRATA_ULANE, &c->words[3][0][0], at);
    }
    if (!STRATA_ALL_SET(cached)) {
      const StrataWords4 fresh = strata_render_seeds(pixel, block, stream, k0, k1);
      const STRATA_ULANE keep = STRATA_AS(uint, cached);
      seed.x = select(fresh.x, seed.x, keep);
      seed.y = select(fresh.y, seed.y, keep);
      seed.z = select(fresh.z, seed.z, keep);
      seed.w = select(fresh.w, seed.w, keep);
    }
  }
  return strata_render_points(sampler, w, seed, sample, spp);
}
