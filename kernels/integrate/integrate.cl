// integrate: the moments of each chunk of STRATA_CHUNK consecutive samples
// of a batch (or of the whole batch, if smaller), written as (mean, M2, n,
// nonfinite). The host merges chunks and then batches in index order, so the
// result depends on the chunk size (fixed) and never on the work-group size.
//
// Defined by the host before this file: what job.cl needs (and job.cl
// itself), STRATA_SAMPLER (a number of common/shared.h), and for rejection
// STRATA_REJECTION_MAX and the user's strata_pdf_x().

#define STRATA_ITERS (STRATA_CHUNK / STRATA_WIDTH)

// The batch a chunk belongs to.
typedef struct {
  uint size;   // its samples
  uint in_launch;  // its position among the launch's batches
  uint key;    // latin: the key of its permutations
} strata_batch;

// A cheap 32-bit mixer (the finalizer of MurmurHash3, constants from its
// public description) for permutation keys.
STRATA_INLINE uint strata_mix(uint h) {
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

#if STRATA_SAMPLER == STRATA_SAMPLER_LATIN
// One step of a keyed bijection of [0, mask]: each operation (xor with a
// constant, multiplication by an odd number, xor with a right shift, adding a
// constant, all mod mask + 1) is invertible on it.
STRATA_INLINE STRATA_ULANE strata_permute_step(STRATA_ULANE i, uint mask, uint key) {
  i = (i ^ (key & mask)) * 0x9e3779b1u & mask;
  i ^= i >> 3;
  i = (i * 0x2c1b3c6du + (key >> 8)) & mask;
  i ^= i >> 7;
  i = (i * 0x297a2d39u) & mask;
  i ^= i >> 11;
  return i;
}

// A pseudo-random permutation of [0, n) by cycle walking: apply the bijection
// of the enclosing power of two until the value lands below n (at most a
// couple of steps on average, since n > (mask + 1) / 2). A start below n
// always ends: its own cycle returns to it.
STRATA_INLINE STRATA_ULANE strata_permute(STRATA_ULANE i, uint n, uint key) {
  // Lanes past the end of a batch (the last step of a short one) start at 0:
  // a cycle of the bijection may lie wholly at or above n, and a walk that
  // starts there would never end.
  i = select(i, (STRATA_ULANE)0, i >= n);
  uint mask = n - 1;
  mask |= mask >> 1;
  mask |= mask >> 2;
  mask |= mask >> 4;
  mask |= mask >> 8;
  mask |= mask >> 16;
  STRATA_ULANE p = strata_permute_step(i, mask, key);
  while (STRATA_ANY(p >= n)) p = select(p, strata_permute_step(p, mask, key), p >= n);
  return p;
}
#endif

#if STRATA_IMPORTANCE == STRATA_IMPORTANCE_REJECTION
// A uniform point of the domain for the unit-cube point u.
STRATA_INLINE void strata_place(real* u, real* x, const strata_job* job) {
#if STRATA_DOMAIN == STRATA_DOMAIN_BOX
  for (int i = 0; i < DIMS; ++i) x[i] = job->reals[i] + job->reals[DIMS + i] * u[i];
#else
  STRATA_WARP(u, x);
#endif
}

// Rejection from the uniform envelope (common/warps.cl): a kept x has
// density pdf (if pdf <= max everywhere), and the sample is f(x) / pdf(x).
// The point into x and its density into *p; the lanes that kept one. A
// lane still rejected after STRATA_MAX_TRIES candidates gives NaN, which the
// moments count and leave out. *tries gains each valid lane's candidates.
STRATA_INLINE STRATA_ILANE strata_rejection_point(real* u, STRATA_WLANE index, STRATA_ILANE valid,
                                                  const strata_job* job, STRATA_ULANE* tries,
                                                  real* x, real* p_out) {
  const strata_scalar bound = (strata_scalar)STRATA_REJECTION_MAX;
  real cand[DIMS];
  strata_place(u, x, job);
  real p = strata_pdf_x(x, job->reals, job->ints);
  STRATA_ILANE kept = strata_rejection_keeps(
      strata_rejection_uniform(index, job->key0, job->key1, job->stream, 0), bound, p);
  STRATA_ULANE n = 1;
  for (uint k = 1; k < STRATA_MAX_TRIES && STRATA_ANY(~kept & valid); ++k) {
    real w[STRATA_UDIMS];
    strata_rejection_candidate(w, index, job->key0, job->key1, job->stream, k);
    strata_place(w, cand, job);
    const real a = strata_rejection_uniform(index, job->key0, job->key1, job->stream, k);
    const real pc = strata_pdf_x(cand, job->reals, job->ints);
    const STRATA_ILANE take = ~kept & strata_rejection_keeps(a, bound, pc);
    for (int i = 0; i < DIMS; ++i) x[i] = STRATA_RSELECT(x[i], cand[i], take);
    p = STRATA_RSELECT(p, pc, take);
    n += STRATA_AS(uint, STRATA_MASK(~kept != 0)) & 1u;
    kept |= take;
  }
  *tries += select((STRATA_ULANE)0, n, STRATA_AS(uint, valid) != 0);
  *p_out = p;
  return kept;
}

#if STRATA_COMPONENTS == 1
STRATA_INLINE real strata_rejection(real* u, STRATA_WLANE index, STRATA_ILANE valid,
                                    const strata_job* job, STRATA_ULANE* tries) {
  real x[DIMS], p;
  const STRATA_ILANE kept = strata_rejection_point(u, index, valid, job, tries, x, &p);
  const real v = strata_integrand(x, job->reals, job->ints) / p;
  return STRATA_RSELECT((real)NAN, v, kept);
}
#else
STRATA_INLINE void strata_rejection_k(real* u, STRATA_WLANE index, STRATA_ILANE valid,
                                      const strata_job* job, STRATA_ULANE* tries, real* out) {
  real x[DIMS], p;
  const STRATA_ILANE kept = strata_rejection_point(u, index, valid, job, tries, x, &p);
  for (int k = 0; k < STRATA_COMPONENTS; ++k) out[k] = (real)NAN;
  strata_integrand_k(x, out, job->reals, job->ints);
  for (int k = 0; k < STRATA_COMPONENTS; ++k)
    out[k] = STRATA_RSELECT((real)NAN, out[k] / p, kept);
}
#endif
#endif

// The unit-cube points u of the STRATA_WIDTH samples jb .. jb+W-1 of a
// batch whose sample 0 has global index g - jb. *s_base is jb's stratum (j
// mod S), advanced here for the next step. A stratified sample's cell
// weight goes to *weight (other samplers leave it alone).
STRATA_INLINE void strata_point(uint jb, ulong g, const strata_job* job, const strata_batch* bt,
                                uint* s_base, STRATA_DLANE* weight, real* u) {
  const STRATA_ULANE iota = STRATA_IOTA;
#if STRATA_SAMPLER == STRATA_SAMPLER_SOBOL
  // Point j of the batch's scrambled Sobol' net: the xor of the scrambled
  // direction numbers of j's set bits, then the digital shift.
  const STRATA_ULANE j = jb + iota;
  __global const uint* w = job->sobol + (ulong)bt->in_launch * STRATA_UDIMS * (job->sobol_bits + 1);
  for (int d = 0; d < STRATA_UDIMS; ++d, w += job->sobol_bits + 1) {
    STRATA_ULANE v = (STRATA_ULANE)(w[job->sobol_bits]);
    for (uint k = 0; k < job->sobol_bits; ++k)
      v ^= select((STRATA_ULANE)0, (STRATA_ULANE)(w[k]), ((j >> k) & 1u) != 0);
#if STRATA_DOUBLE
    u[d] = (STRATA_CONVERT(double, v) + 0.5) * 0x1p-32;
#else
    u[d] = STRATA_CONVERT(float, v >> 9) * 0x1p-23f + 0x1p-24f;  // 23 bits: the top
                                                                 // midpoint stays below 1
#endif
  }
#else
  strata_uniforms(u, g + STRATA_CONVERT(ulong, iota), job->key0, job->key1, job->stream);
#endif

#if STRATA_SAMPLER == STRATA_SAMPLER_LATIN
  // Latin hypercube: on every axis, sample j sits in its own slice
  // perm_d(j) of the batch's n slices, jittered inside it.
  {
    const STRATA_ULANE j = jb + iota;
    const strata_scalar inv_n = (strata_scalar)1 / (strata_scalar)bt->size;
    for (int d = 0; d < STRATA_UDIMS; ++d) {
      const STRATA_ULANE p = strata_permute(j, bt->size, strata_mix(bt->key ^ (uint)d * 0x9e3779b9u));
      u[d] = fmin((STRATA_CONVERT(STRATA_REAL_T, p) + u[d]) * inv_n, (real)STRATA_ONE_BELOW);
    }
  }
#endif

#if STRATA_SAMPLER == STRATA_SAMPLER_STRATIFIED
  __constant uint* strata_layout = job->layout;
  __constant double* strata_inv = job->inv;
  const uint axes = strata_layout[0];
  if (axes > 0) {
    const uint n_strata = strata_layout[1];
    const uint n_extra = strata_layout[2];
    // Sample j sits in stratum j mod S; its digits in the mixed radix
    // (radix[0], radix[1], ...) are its cell on each stratified axis, and
    // the uniform already in u[a] is the jitter inside the cell.
    STRATA_ULANE s = *s_base + iota;
    while (STRATA_ANY(s >= n_strata)) s = select(s, s - n_strata, s >= n_strata);
    // Strata below n_extra hold one sample more than the others, so their
    // samples weigh less: the batch mean stays the mean over cells.
    *weight = STRATA_DSELECT((STRATA_DLANE)strata_inv[axes + 1], (STRATA_DLANE)strata_inv[axes],
                             STRATA_MASK(s < n_extra));
#if STRATA_UDIMS <= 64
#pragma unroll
#endif
    for (int a = 0; a < STRATA_UDIMS; ++a) {
      if (a < (int)axes) {
        const uint m = strata_layout[3 + a];
        const double inv = strata_inv[a];
        // Exact s / m for s < 2^24 through a float reciprocal: the
        // quotient is off by at most one, which the remainder corrects.
        STRATA_ULANE q = STRATA_CONVERT(uint, STRATA_CONVERT(float, s) * (float)inv);
        const STRATA_ILANE r = STRATA_AS(int, s - q * m);
        q = q - STRATA_AS(uint, STRATA_MASK(r >= (int)m)) + STRATA_AS(uint, STRATA_MASK(r < 0));
        const STRATA_ULANE digit = s - q * m;
        const real cell = fmin((STRATA_CONVERT(STRATA_REAL_T, digit) + u[a]) * (strata_scalar)inv,
                               (real)STRATA_ONE_BELOW);
        u[a] = cell;
        s = q;
      }
    }
    *s_base += STRATA_WIDTH;
    while (*s_base >= n_strata) *s_base -= n_strata;
  }
#endif

}

#if STRATA_COMPONENTS == 1
// The integrand at those samples (strata_point).
STRATA_INLINE real strata_eval(uint jb, ulong g, const strata_job* job, const strata_batch* bt,
                               uint* s_base, STRATA_ULANE* tries, STRATA_DLANE* weight) {
  real u[STRATA_UDIMS];
  strata_point(jb, g, job, bt, s_base, weight, u);
#if STRATA_IMPORTANCE == STRATA_IMPORTANCE_REJECTION
  const STRATA_ULANE iota = STRATA_IOTA;
  return strata_rejection(u, g + STRATA_CONVERT(ulong, iota),
                          STRATA_AS(int, STRATA_MASK(jb + iota < bt->size)), job, tries);
#else
  return strata_value(u, job);
#endif
}
#else
// The integrand's components at those samples, into out.
STRATA_INLINE void strata_eval_k(uint jb, ulong g, const strata_job* job, const strata_batch* bt,
                                 uint* s_base, STRATA_ULANE* tries, STRATA_DLANE* weight,
                                 real* out) {
  real u[STRATA_UDIMS];
  strata_point(jb, g, job, bt, s_base, weight, u);
#if STRATA_IMPORTANCE == STRATA_IMPORTANCE_REJECTION
  const STRATA_ULANE iota = STRATA_IOTA;
  strata_rejection_k(u, g + STRATA_CONVERT(ulong, iota),
                     STRATA_AS(int, STRATA_MASK(jb + iota < bt->size)), job, tries, out);
#else
  strata_values(u, job, out);
#endif
}
#endif

// A sample's value in double, as the batch mean takes it: a stratified
// sample's scaled by its cell's weight (exactly 1 when the grid divides the
// batch), any other's as it is.
#if STRATA_SAMPLER == STRATA_SAMPLER_STRATIFIED
#define STRATA_WEIGH(v, w) (STRATA_CONVERT(double, v) * (w))
#else
#define STRATA_WEIGH(v, w) STRATA_CONVERT(double, v)
#endif

// Lane-wise accumulation of one step. Shifted sums: accumulating v - K with K
// the lane's first value keeps M2 = S2 - S1^2/n free of cancellation when the
// mean dwarfs the spread.
#define STRATA_ACCUMULATE(v, w, jb, first)                                       \
  do {                                                                           \
    const STRATA_ILANE valid_ = STRATA_MASK((jb) + iota < batch_size);           \
    const STRATA_DLANE dv_ = STRATA_WEIGH(v, w);                                 \
    const STRATA_ILANE finite_ = STRATA_MASK(isfinite(v)) & valid_;              \
    nonfinite -= valid_ & ~finite_;                                              \
    count -= finite_;                                                            \
    if (first) shift = STRATA_DSELECT((STRATA_DLANE)0.0, dv_, finite_);          \
    const STRATA_DLANE d_ = STRATA_DSELECT((STRATA_DLANE)0.0, dv_ - shift, finite_); \
    s1 += d_;                                                                    \
    s2 = fma(d_, d_, s2);                                                        \
  } while (0)

#if STRATA_COMPONENTS == 1
// Steps `it` and `it + 1` of the chunk: their indices ja, jb, values va, vb
// and weights wa, wb.
#define STRATA_TWO_STEPS(it)                                                                \
  const uint ja = j0 + (it)*STRATA_WIDTH, jb = ja + STRATA_WIDTH;                           \
  const ulong ga = g0 + (it)*STRATA_WIDTH;                                                  \
  STRATA_DLANE wa = (STRATA_DLANE)1.0, wb = (STRATA_DLANE)1.0;                              \
  const real va = strata_eval(ja, ga, job, &bt, &s_base, &tries, &wa);                      \
  const real vb = strata_eval(jb, ga + STRATA_WIDTH, job, &bt, &s_base, &tries, &wb)

// strata_layout: [0] stratified axes k, [1] strata S = prod radix, [2] strata
// r that hold n + 1 samples (n = floor(batch / S); the others hold n),
// [3 .. 3+k) radix per axis. strata_inv: [a] = 1 / radix[a] for a < k, then
// the weights of a sample in a stratum below r and in one from r on
// (src/rng/grid.hpp's cell_weight).
STRATA_INLINE void strata_chunk(uint gid, ulong first_sample, uint batch_size,
                                uint chunks_per_batch, const strata_job* job,
                                __global double* out_moments, __global uint* out_counts,
                                __global ulong* out_tries) {
  const uint batch = gid / chunks_per_batch;
  const uint j0 = (gid - batch * chunks_per_batch) * STRATA_CHUNK;
  const ulong g0 = first_sample + (ulong)batch * batch_size + j0;
  const STRATA_ULANE iota = STRATA_IOTA;
  // The batch's key: from the seed, the stream and the global index of its
  // first sample, which no other batch of the job shares.
  const ulong start = g0 - j0;
  const strata_batch bt = {
      batch_size, batch,
      strata_mix(job->key0 ^ strata_mix(job->key1 ^ strata_mix(job->stream ^ strata_mix(
                     (uint)start ^ strata_mix((uint)(start >> 32))))))};
  uint s_base = 0;
#if STRATA_SAMPLER == STRATA_SAMPLER_STRATIFIED
  if (job->layout[0] > 0) s_base = j0 % job->layout[1];
#endif

  STRATA_DLANE shift = 0, s1 = 0, s2 = 0;
  STRATA_ILANE count = 0, nonfinite = 0;
  STRATA_ULANE tries = 0;  // rejection: candidates drawn by valid lanes
  // Fast path, for a chunk that lies inside its batch: no lane masks and no
  // per-sample NaN test. If a NaN or Inf did occur, the lane sums show it at
  // the end, and the careful path below redoes the chunk. Without one, both
  // paths do the same arithmetic, so the result bits do not depend on which
  // path ran.
  bool careful = j0 + STRATA_CHUNK > batch_size;
  if (!careful) {
    const uint s_start = s_base;
    // Two steps per trip: their Philox and integrand work is independent, so
    // the compiler can interleave them; the sums still run in sample order.
    for (uint it = 0; it < STRATA_ITERS; it += 2) {
      STRATA_TWO_STEPS(it);
      const STRATA_DLANE da = STRATA_WEIGH(va, wa), db = STRATA_WEIGH(vb, wb);
      if (it == 0) shift = da;
      const STRATA_DLANE ea = da - shift, eb = db - shift;
      s1 += ea;
      s2 = fma(ea, ea, s2);
      s1 += eb;
      s2 = fma(eb, eb, s2);
    }
    count = (STRATA_ILANE)(STRATA_ITERS);
    careful = STRATA_ANY(STRATA_MASK(!isfinite(s1 + s2)));
    if (careful) {
      s_base = s_start;
      shift = 0;
      s1 = 0;
      s2 = 0;
      count = 0;
      tries = 0;
    }
  }
  if (careful) {
    // Only as many steps as the batch still has samples (a short last chunk,
    // or a batch smaller than a chunk), rounded up to whole trips.
    const uint left = min(batch_size - j0, (uint)STRATA_CHUNK);
    const uint steps = (left + 2 * STRATA_WIDTH - 1) / (2 * STRATA_WIDTH) * 2;
    for (uint it = 0; it < steps; it += 2) {
      STRATA_TWO_STEPS(it);
      STRATA_ACCUMULATE(va, wa, ja, it == 0);
      STRATA_ACCUMULATE(vb, wb, jb, 0);
    }
  }

  double n, mean, m2;
  strata_merge_lanes(count, shift, s1, s2, STRATA_MERGE_RATIO, &n, &mean, &m2);
  int bad_l[STRATA_WIDTH];
  STRATA_STORE(nonfinite, bad_l);
  uint bad = 0;
  for (int l = 0; l < STRATA_WIDTH; ++l) bad += (uint)bad_l[l];
  out_moments[2 * gid] = mean;
  out_moments[2 * gid + 1] = m2;
  out_counts[2 * gid] = (uint)n;
  out_counts[2 * gid + 1] = bad;
#if STRATA_IMPORTANCE == STRATA_IMPORTANCE_REJECTION
  uint tries_l[STRATA_WIDTH];
  STRATA_STORE(tries, tries_l);
  ulong all = 0;
  for (int l = 0; l < STRATA_WIDTH; ++l) all += tries_l[l];
  out_tries[gid] = all;
#endif
}
#endif

#if STRATA_COMPONENTS > 1
#define STRATA_K STRATA_COMPONENTS
#define STRATA_PAIRS (STRATA_K * (STRATA_K - 1) / 2)

// strata_chunk for an integrand of STRATA_K components: a sample counts for
// all of them or (any one NaN or Inf) for none. Each lane keeps shifted sums
// per component (and, with STRATA_CROSS, of the products of every pair),
// merged over lanes in order by Chan's formula as strata_merge_lanes does;
// the chunk's record is K means, K M2 and the pairs' co-moments.
STRATA_INLINE void strata_chunk_k(uint gid, ulong first_sample, uint batch_size,
                                  uint chunks_per_batch, const strata_job* job,
                                  __global double* out_moments, __global uint* out_counts,
                                  __global ulong* out_tries) {
  const uint batch = gid / chunks_per_batch;
  const uint j0 = (gid - batch * chunks_per_batch) * STRATA_CHUNK;
  const ulong g0 = first_sample + (ulong)batch * batch_size + j0;
  const STRATA_ULANE iota = STRATA_IOTA;
  const ulong start = g0 - j0;
  const strata_batch bt = {
      batch_size, batch,
      strata_mix(job->key0 ^ strata_mix(job->key1 ^ strata_mix(job->stream ^ strata_mix(
                     (uint)start ^ strata_mix((uint)(start >> 32))))))};
  uint s_base = 0;
#if STRATA_SAMPLER == STRATA_SAMPLER_STRATIFIED
  if (job->layout[0] > 0) s_base = j0 % job->layout[1];
#endif
  STRATA_DLANE shift[STRATA_K], s1[STRATA_K], s2[STRATA_K];
  for (int k = 0; k < STRATA_K; ++k) shift[k] = s1[k] = s2[k] = 0;
#if STRATA_CROSS
  STRATA_DLANE s12[STRATA_PAIRS];
  for (int q = 0; q < STRATA_PAIRS; ++q) s12[q] = 0;
#endif
  STRATA_ILANE count = 0, nonfinite = 0;
  STRATA_ULANE tries = 0;
  const uint left = min(batch_size - j0, (uint)STRATA_CHUNK);
  const uint steps = (left + STRATA_WIDTH - 1) / STRATA_WIDTH;
  for (uint it = 0; it < steps; ++it) {
    const uint ja = j0 + it * STRATA_WIDTH;
    STRATA_DLANE w = (STRATA_DLANE)1.0;
    real v[STRATA_K];
    strata_eval_k(ja, g0 + it * STRATA_WIDTH, job, &bt, &s_base, &tries, &w, v);
    const STRATA_ILANE valid = STRATA_MASK(ja + iota < batch_size);
    STRATA_ILANE finite = valid;
    for (int k = 0; k < STRATA_K; ++k) finite &= STRATA_MASK(isfinite(v[k]));
    nonfinite -= valid & ~finite;
    count -= finite;
    STRATA_DLANE d[STRATA_K];
    for (int k = 0; k < STRATA_K; ++k) {
      const STRATA_DLANE dv = STRATA_WEIGH(v[k], w);
      if (it == 0) shift[k] = STRATA_DSELECT((STRATA_DLANE)0.0, dv, finite);
      d[k] = STRATA_DSELECT((STRATA_DLANE)0.0, dv - shift[k], finite);
      s1[k] += d[k];
      s2[k] = fma(d[k], d[k], s2[k]);
    }
#if STRATA_CROSS
    int q = 0;
    for (int i = 0; i < STRATA_K; ++i)
      for (int j = i + 1; j < STRATA_K; ++j, ++q) s12[q] = fma(d[i], d[j], s12[q]);
#endif
  }

  // Over lanes, in lane order: the mean and M2 of each component, and the
  // pairs' co-moments C_ij += Cb_ij + d_i d_j (n (nb / n')).
  int n_l[STRATA_WIDTH];
  STRATA_STORE(count, n_l);
  double mean[STRATA_K], m2[STRATA_K];
  for (int k = 0; k < STRATA_K; ++k) mean[k] = m2[k] = 0;
#if STRATA_CROSS
  double cross[STRATA_PAIRS];
  for (int q = 0; q < STRATA_PAIRS; ++q) cross[q] = 0;
  double s12_l[STRATA_WIDTH];
#endif
  double n = 0;
  for (int l = 0; l < STRATA_WIDTH; ++l) {
    const double nb = (double)n_l[l];
    if (nb == 0) continue;
    const double total = n + nb;
    double k_l[STRATA_WIDTH], a_l[STRATA_WIDTH], b_l[STRATA_WIDTH];
    double delta[STRATA_K], s1b[STRATA_K];
    for (int k = 0; k < STRATA_K; ++k) {
      STRATA_STORE(shift[k], k_l);
      STRATA_STORE(s1[k], a_l);
      STRATA_STORE(s2[k], b_l);
      s1b[k] = a_l[l];
      const double mb = k_l[l] + a_l[l] / nb;
      const double m2b = fmax(b_l[l] - a_l[l] * a_l[l] / nb, 0.0);
      delta[k] = mb - mean[k];
      mean[k] += delta[k] * (nb / total);
      m2[k] += m2b + delta[k] * delta[k] * (n * (nb / total));
    }
#if STRATA_CROSS
    int q = 0;
    for (int i = 0; i < STRATA_K; ++i)
      for (int j = i + 1; j < STRATA_K; ++j, ++q) {
        STRATA_STORE(s12[q], s12_l);
        cross[q] += (s12_l[l] - s1b[i] * s1b[j] / nb) + delta[i] * delta[j] * (n * (nb / total));
      }
#endif
    n = total;
  }
  int bad_l[STRATA_WIDTH];
  STRATA_STORE(nonfinite, bad_l);
  uint bad = 0;
  for (int l = 0; l < STRATA_WIDTH; ++l) bad += (uint)bad_l[l];
  const ulong stride = 2 * STRATA_K + (STRATA_CROSS ? STRATA_PAIRS : 0);
  __global double* o = out_moments + stride * gid;
  for (int k = 0; k < STRATA_K; ++k) {
    o[k] = mean[k];
    o[STRATA_K + k] = m2[k];
  }
#if STRATA_CROSS
  for (int q = 0; q < STRATA_PAIRS; ++q) o[2 * STRATA_K + q] = cross[q];
#endif
  out_counts[2 * gid] = (uint)n;
  out_counts[2 * gid + 1] = bad;
#if STRATA_IMPORTANCE == STRATA_IMPORTANCE_REJECTION
  uint tries_l[STRATA_WIDTH];
  STRATA_STORE(tries, tries_l);
  ulong all = 0;
  for (int l = 0; l < STRATA_WIDTH; ++l) all += tries_l[l];
  out_tries[gid] = all;
#endif
}
#define STRATA_CHUNK_OF strata_chunk_k
#else
#define STRATA_CHUNK_OF strata_chunk
#endif

// Work-item w computes chunks w*per_item .. w*per_item + per_item - 1. The
// host asks for more than one only when batches are smaller than a chunk, so
// that a run of many tiny batches (a sweep from N = 1000) still gives each
// work-item a few thousand samples; a chunk's bits do not depend on which
// work-item computes it.
__kernel void strata_integrate(ulong first_sample, uint batch_size, uint chunks_per_batch,
                               uint chunks, uint per_item, uint key0, uint key1, uint stream,
                               __constant uint* strata_layout, __constant double* strata_inv,
                               STRATA_REALS_SPACE strata_scalar* reals, __constant long* ints,
                               __global const uint* sobol, uint sobol_bits,
                               __global double* out_moments, __global uint* out_counts,
                               __global ulong* out_tries, __global const strata_scalar* table,
                               uint table_bins, ulong point_samples, uint reals_stride,
                               uint common_random_numbers) {
  const uint first = get_global_id(0) * per_item;
  for (uint c = first; c < min(first + per_item, chunks); ++c) {
    strata_job job = {key0,  key1,       stream, reals, ints, strata_layout, strata_inv,
                      sobol, sobol_bits, table, table_bins};
    ulong from = first_sample;
    // A grid (point_samples > 0): its points' batches follow one another,
    // and a chunk's point is its batch's; its values are the point's row of
    // reals, and with common random numbers its samples are numbered within
    // the point, so that every point draws the same ones.
    if (point_samples) {
      const ulong point = (first_sample + (ulong)(c / chunks_per_batch) * batch_size) / point_samples;
      job.reals = reals + point * reals_stride;
      if (common_random_numbers) from -= point * point_samples;
    }
    STRATA_CHUNK_OF(c, from, batch_size, chunks_per_batch, &job, out_moments, out_counts,
                    out_tries);
  }
}
