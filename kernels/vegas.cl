// vegas: one iteration of VEGAS+ (Lepage, J. Comput. Phys. 439 (2021)
// 110386). The host cuts the y cube into STRATA_UDIMS-dimensional
// hypercubes, nstrat to an axis, and gives hypercube h the samples
// hcube_start[h] .. hcube_start[h+1]-1 of the iteration; sample j's
// uniforms are Philox at index first_sample + j, as in plain sampling. In
// its hypercube they place y, the packed map (`grid`) turns y into u with
// Jacobian J, and the value f(x(u)) J is what the estimator averages.
//
// Work-item p owns the hypercubes part_first[p] .. part_first[p+1]-1. It
// writes each one's sigma (the spread of its values, for the next
// allocation), and for its part the sums over its hypercubes of mean_h and
// of var_h / n_h, its finite and nonfinite counts, and a histogram per axis
// of the map's training data by interval (see strata_vegas_flush). Parts
// are made by the host from the allocation alone, so the bits never depend
// on the device or its work-group size. Defined by the host before this
// file, with integrate.cl: everything integrate.cl needs.

// What an iteration trains the map on (kernel argument `train`): nothing
// (the last iteration, after which the map is not refined), the VEGAS rule,
// or |f J| (a tabulation pilot).
#define STRATA_TRAIN_NONE 0
#define STRATA_TRAIN_VEGAS 1
#define STRATA_TRAIN_ABS 2

// Samples per step of the kernel's loop: two vectors of lanes, as in
// integrate.cl, whose independent chains (Philox rounds, the map, the
// integrand) overlap in the core. Measured 10% faster than one.
#define STRATA_STEP (2 * STRATA_WIDTH)

// A part's running sums, in hypercube order.
typedef struct {
  double mean, var;
  uint n, bad;
} strata_vegas_part;

// Ends hypercube h. When hypercubes are finer than the map's intervals
// (cells_per_bin > 0, each lying inside one interval per axis) the map
// trains on their variance, as GSL's VEGAS does in its stratified mode: the
// intervals then gather where stratification still leaves variance, rather
// than where f^2 is large. Otherwise each sample's (f J)^2 trains it, in the
// kernel's loop.
// `cell_bin` holds the interval of h on each axis. out_sigma is written
// only when the host asks for it (want_sigma), for the next allocation.
STRATA_INLINE void strata_vegas_flush(uint h, uint n, uint bad, double shift, double s1, double s2,
                                      uint cells_per_bin, uint want_sigma, uint bins,
                                      const int* cell_bin, __global double* hist,
                                      __global double* out_sigma, strata_vegas_part* part) {
  part->n += n;
  part->bad += bad;
  if (n > 0) part->mean += shift + s1 / n;
  const double var = n > 1 ? fmax(s2 - s1 * s1 / n, 0.0) / (n - 1) : 0.0;
  if (want_sigma) out_sigma[h] = sqrt(var);
  if (n < 2) return;
  part->var += var / n;
  if (cells_per_bin)
    for (int d = 0; d < STRATA_UDIMS; ++d) hist[d * bins + cell_bin[d]] += var / n;
}

__kernel void strata_vegas(ulong first_sample, uint first_part, uint parts, uint nstrat,
                           uint strat_axes, uint bins,
                           uint cells_per_bin, uint want_sigma, uint train, uint key0,
                           uint key1, uint stream,
                           __constant strata_scalar* reals, __constant long* ints,
                           __global const uint* part_first, __global const uint* hcube_start,
                           __global const ulong* grid, __global double* out_sigma,
                           __global double* out_parts, __global uint* out_part_counts,
                           __global double* out_hist) {
  const uint gid = get_global_id(0);
  if (gid >= parts) return;
  const uint part = first_part + gid;
  const strata_job job = {key0, key1, stream, reals, ints, 0, 0, 0, 0, 0};
  const STRATA_ULANE iota = STRATA_IOTA;
  const uint h_begin = part_first[part], h_end = part_first[part + 1];
  const uint j_end = hcube_start[h_end];
  __global double* hist = out_hist + (ulong)gid * STRATA_UDIMS * bins;
  for (uint i = 0; i < STRATA_UDIMS * bins; ++i) hist[i] = 0;
  strata_vegas_part sums = {0, 0, 0, 0};

  // The walker: the hypercube of the next lane to place.
  uint h = h_begin;
  uint next = hcube_start[h + 1];
  // The hypercube being summed: shifted sums, as in integrate.cl.
  // (none yet: the first sample starts it)
  uint acc_h = 0xffffffffu, acc_n = 0, acc_bad = 0;
  int acc_bin[STRATA_UDIMS];
  double acc_inv_nh = 1.0 / (double)(next - hcube_start[h]);
  double shift = 0, s1 = 0, s2 = 0;

  const strata_scalar inv_m = (strata_scalar)1 / (strata_scalar)nstrat;
  const strata_scalar fbins = (strata_scalar)bins;
  const strata_scalar unit = (strata_scalar)0x1p-31;  // kVegasEdgeUnit
  const float inv_mf = 1.0f / (float)nstrat;
  // nstrat = 2^log2m (as in many dimensions, where it divides the bins):
  // then h's digits are bit fields, each found on its own.
  const int pow2 = (nstrat & (nstrat - 1)) == 0;
  const int log2m = 31 - clz(nstrat);
  int bin[STRATA_UDIMS * STRATA_STEP];
  double val[STRATA_STEP];
  uint hs[STRATA_STEP];

  for (uint j0 = hcube_start[h_begin]; j0 < j_end; j0 += STRATA_STEP) {
    // Each lane's hypercube, walking forward (every hypercube has at least
    // 2 samples). Lanes past the part's end repeat the last.
    for (int l = 0; l < STRATA_STEP; ++l) {
      if (j0 + l < j_end)
        while (j0 + l >= next) next = hcube_start[++h + 1];
      hs[l] = h;
    }
#pragma unroll
    for (int k = 0; k < 2; ++k) {
      STRATA_ULANE hv = STRATA_LOAD(hs + k * STRATA_WIDTH);
      const STRATA_ULANE h0 = hv;
      real u[STRATA_UDIMS];
      strata_uniforms(u, first_sample + j0 + k * STRATA_WIDTH + STRATA_CONVERT(ulong, iota), key0,
                      key1, stream);
      // The Jacobian in double: in single precision a product over a hundred
      // axes would underflow or overflow.
      STRATA_DLANE jac = 1;
#if STRATA_UDIMS <= 64
#pragma unroll
#endif
      for (int d = 0; d < STRATA_UDIMS; ++d) {
        // The hypercube's cell on axis d: digit d of h in base nstrat. In
        // general the next of a chain of remainders: h < 2^20, so the float
        // quotient is off by at most one, which the remainder corrects.
        // Axes past strat_axes are one stratum.
        real y = u[d];
        if (d < (int)strat_axes && pow2) {
          y = (STRATA_CONVERT(STRATA_REAL_T, (h0 >> (uint)(d * log2m)) & (nstrat - 1)) + u[d]) *
              inv_m;
        } else if (d < (int)strat_axes) {
          STRATA_ULANE q = STRATA_CONVERT(uint, STRATA_CONVERT(float, hv) * inv_mf);
          const STRATA_ILANE r = STRATA_AS(int, hv - q * nstrat);
          q = q - STRATA_AS(uint, STRATA_MASK(r >= (int)nstrat)) +
              STRATA_AS(uint, STRATA_MASK(r < 0));
          y = (STRATA_CONVERT(STRATA_REAL_T, hv - q * nstrat) + u[d]) * inv_m;
          hv = q;
        }
        const real t = y * fbins;
        const STRATA_ILANE b = min(STRATA_CONVERT(int, t), (int)bins - 1);
        STRATA_STORE(b, bin + d * STRATA_STEP + k * STRATA_WIDTH);
        // The interval's edge and width in one word (VegasMap::packed).
        const STRATA_WLANE g = STRATA_GATHER_AS(STRATA_WLANE, grid + (ulong)d * bins, b);
        const real lo = STRATA_CONVERT(STRATA_REAL_T, STRATA_CONVERT(uint, g)) * unit;
        const real width = STRATA_CONVERT(STRATA_REAL_T, STRATA_CONVERT(uint, g >> 32)) * unit;
        u[d] = fmin(lo + width * (t - STRATA_CONVERT(STRATA_REAL_T, b)), (real)STRATA_ONE_BELOW);
        jac *= STRATA_CONVERT(double, width) * (double)bins;
      }
      const STRATA_DLANE v = STRATA_CONVERT(double, strata_value(u, &job)) * jac;
      STRATA_STORE(v, val + k * STRATA_WIDTH);
    }

    // In sample order: the hypercube sums and the map's training data.
    for (int l = 0; l < STRATA_STEP && j0 + l < j_end; ++l) {
      if (hs[l] != acc_h) {
        if (acc_h != 0xffffffffu)
          strata_vegas_flush(acc_h, acc_n, acc_bad, shift, s1, s2, cells_per_bin, want_sigma, bins,
                             acc_bin, hist, out_sigma, &sums);
        acc_h = hs[l];
        if (cells_per_bin)
          for (int d = 0; d < STRATA_UDIMS; ++d) acc_bin[d] = bin[d * STRATA_STEP + l];
        acc_inv_nh = 1.0 / (double)(hcube_start[acc_h + 1] - hcube_start[acc_h]);
        acc_n = acc_bad = 0;
        s1 = s2 = 0;
      }
      const double x = val[l];
      if (!isfinite(x)) {
        ++acc_bad;
        continue;
      }
      if (acc_n == 0) shift = x;
      const double e = x - shift;
      s1 += e;
      s2 = fma(e, e, s2);
      ++acc_n;
      if (train && !cells_per_bin) {
        // (f J)^2, or |f J| for a tabulation pilot, per the sampling density.
        const double w = (train == STRATA_TRAIN_ABS ? fabs(x) : x * x) * acc_inv_nh;
        for (int d = 0; d < STRATA_UDIMS; ++d) hist[d * bins + bin[d * STRATA_STEP + l]] += w;
      }
    }
  }
  if (acc_h != 0xffffffffu)
    strata_vegas_flush(acc_h, acc_n, acc_bad, shift, s1, s2, cells_per_bin, want_sigma, bins,
                       acc_bin, hist, out_sigma, &sums);
  out_parts[2 * gid] = sums.mean;
  out_parts[2 * gid + 1] = sums.var;
  out_part_counts[2 * gid] = sums.n;
  out_part_counts[2 * gid + 1] = sums.bad;
}

// ---------------------------------------------------------------------------
// strata_vegas_lanes: the same iteration with hypercubes, not samples, in
// the lanes. Lane l of a group holds one hypercube and draws its samples in
// order, so its sums stay in registers and its cell is found once. That
// wastes the lanes whose hypercube has fewer samples than the group's
// largest, so it runs where the counts are (nearly) equal: the even
// allocation, where hypercube h has k + (h < r) samples and the first
// start[h] = h k + min(h, r), all found here without a table. Part p is
// the groups p * groups_per_part .. (p + 1) * groups_per_part - 1 of W
// hypercubes.

// Lane-wise shifted sums (as in integrate.cl: accumulating v - K with K the
// lane's first finite value keeps the variance free of cancellation), with
// negated counts (masks are -1).
typedef struct {
  STRATA_DLANE shift, s1, s2;
  STRATA_ILANE cnt, bad;
} strata_vegas_acc;

// Each lane's cell of hypercube h on every stratified axis (the digits of h
// in base nstrat, by the remainder chain of strata_vegas), as a real, and,
// when hypercubes lie inside the map's intervals, that interval.
STRATA_INLINE void strata_vegas_corner(STRATA_ULANE h, uint nstrat, uint strat_axes,
                                       uint cells_per_bin, real* corner, int* cell) {
  const float inv_mf = 1.0f / (float)nstrat;
  for (int d = 0; d < STRATA_UDIMS; ++d) {
    if (d >= (int)strat_axes) break;
    STRATA_ULANE q = STRATA_CONVERT(uint, STRATA_CONVERT(float, h) * inv_mf);
    const STRATA_ILANE r = STRATA_AS(int, h - q * nstrat);
    q = q - STRATA_AS(uint, STRATA_MASK(r >= (int)nstrat)) + STRATA_AS(uint, STRATA_MASK(r < 0));
    const STRATA_ULANE digit = h - q * nstrat;
    corner[d] = STRATA_CONVERT(STRATA_REAL_T, digit);
    if (cells_per_bin) STRATA_STORE(STRATA_AS(int, digit / cells_per_bin), cell + d * STRATA_WIDTH);
    h = q;
  }
}

// One sample per lane: uniforms at `index`, placed in the lane's cell,
// through the packed map, f J accumulated where `active`, and, when the map
// trains per sample, its training data (weighted by the lane's 1/n).
STRATA_INLINE void strata_vegas_draw(STRATA_WLANE index, STRATA_ILANE active, const real* corner,
                                     strata_scalar inv_m, uint strat_axes, uint bins,
                                     __global const ulong* grid, uint train_per_sample,
                                     uint train, STRATA_DLANE inv_n, __global double* hist,
                                     const strata_job* job, strata_vegas_acc* a) {
  const strata_scalar fbins = (strata_scalar)bins;
  const strata_scalar unit = (strata_scalar)0x1p-31;  // kVegasEdgeUnit
  real u[STRATA_UDIMS];
  int bin[STRATA_UDIMS * STRATA_WIDTH];
  strata_uniforms(u, index, job->key0, job->key1, job->stream);
  STRATA_DLANE jac = 1;
#if STRATA_UDIMS <= 64
#pragma unroll
#endif
  for (int d = 0; d < STRATA_UDIMS; ++d) {
    const real y = d < (int)strat_axes ? (corner[d] + u[d]) * inv_m : u[d];
    const real t = y * fbins;
    const STRATA_ILANE b = min(STRATA_CONVERT(int, t), (int)bins - 1);
    if (train_per_sample) STRATA_STORE(b, bin + d * STRATA_WIDTH);
    const STRATA_WLANE g = STRATA_GATHER_AS(STRATA_WLANE, grid + (ulong)d * bins, b);
    const real lo = STRATA_CONVERT(STRATA_REAL_T, STRATA_CONVERT(uint, g)) * unit;
    const real width = STRATA_CONVERT(STRATA_REAL_T, STRATA_CONVERT(uint, g >> 32)) * unit;
    u[d] = fmin(lo + width * (t - STRATA_CONVERT(STRATA_REAL_T, b)), (real)STRATA_ONE_BELOW);
    jac *= STRATA_CONVERT(double, width) * (double)bins;
  }
  const STRATA_DLANE v = STRATA_CONVERT(double, strata_value(u, job)) * jac;

  const STRATA_ILANE finite = STRATA_MASK(isfinite(v)) & active;
  a->bad += active & ~finite;
  a->shift = STRATA_DSELECT(a->shift, v, finite & STRATA_MASK(a->cnt == 0));
  a->cnt += finite;
  const STRATA_DLANE e = STRATA_DSELECT((STRATA_DLANE)0.0, v - a->shift, finite);
  a->s1 += e;
  a->s2 = fma(e, e, a->s2);

  if (train_per_sample) {
    // (f J)^2, or |f J| for a tabulation pilot, per the sampling density.
    double w[STRATA_WIDTH];
    STRATA_STORE(STRATA_DSELECT((STRATA_DLANE)0.0,
                                (train == STRATA_TRAIN_ABS ? fabs(v) : v * v) * inv_n, finite),
                 w);
    for (int l = 0; l < STRATA_WIDTH; ++l)
      if (w[l] != 0)
        for (int d = 0; d < STRATA_UDIMS; ++d) hist[d * bins + bin[d * STRATA_WIDTH + l]] += w[l];
  }
}

__kernel void strata_vegas_lanes(ulong first_sample, uint first_part, uint parts, uint nstrat,
                                 uint strat_axes, uint bins, uint cells_per_bin, uint want_sigma,
                                 uint train, uint key0, uint key1, uint stream, uint H, uint k,
                                 uint r, uint groups_per_part, __constant strata_scalar* reals,
                                 __constant long* ints, __global const ulong* grid,
                                 __global double* out_sigma, __global double* out_parts,
                                 __global uint* out_part_counts, __global double* out_hist) {
  const uint gid = get_global_id(0);
  if (gid >= parts) return;
  const uint part = first_part + gid;
  const strata_job job = {key0, key1, stream, reals, ints, 0, 0, 0, 0, 0};
  const STRATA_ULANE iota = STRATA_IOTA;
  __global double* hist = out_hist + (ulong)gid * STRATA_UDIMS * bins;
  for (uint i = 0; i < STRATA_UDIMS * bins; ++i) hist[i] = 0;
  const uint train_per_sample = train && !cells_per_bin;
  const strata_scalar inv_m = (strata_scalar)1 / (strata_scalar)nstrat;

  // The part's sums, lane by lane over its groups, then across the lanes.
  STRATA_DLANE part_mean = 0, part_var = 0;
  STRATA_ILANE part_n = 0, part_bad = 0;
  const uint groups = (H + STRATA_WIDTH - 1) / STRATA_WIDTH;
  const uint g_end = min(groups, (part + 1) * groups_per_part);
  for (uint g = part * groups_per_part; g < g_end; ++g) {
    const STRATA_ULANE h = g * STRATA_WIDTH + iota;
    const STRATA_ILANE valid = STRATA_MASK(h < H);
    const STRATA_ULANE n = select((STRATA_ULANE)0, k - STRATA_AS(uint, STRATA_MASK(h < r)),
                                  STRATA_AS(uint, valid) != 0);
    const STRATA_ULANE start = h * k + min(h, (STRATA_ULANE)r);
    // The group's largest: its first lane's.
    const uint most = k + (g * STRATA_WIDTH < r);
    const STRATA_DLANE inv_n = (STRATA_DLANE)1.0 / STRATA_CONVERT(double, max(n, 1u));
    real corner[STRATA_UDIMS];
    int cell[STRATA_UDIMS * STRATA_WIDTH];
    strata_vegas_corner(h, nstrat, strat_axes, cells_per_bin, corner, cell);

    strata_vegas_acc a = {0, 0, 0, 0, 0};
    const STRATA_WLANE base = first_sample + STRATA_CONVERT(ulong, start);
    uint i = 0;
    // Two samples per lane and step, whose chains overlap in the core.
    for (; i + 1 < most; i += 2) {
      strata_vegas_draw(base + i, valid & STRATA_MASK(i < n), corner, inv_m, strat_axes, bins,
                        grid, train_per_sample, train, inv_n, hist, &job, &a);
      strata_vegas_draw(base + (i + 1), valid & STRATA_MASK(i + 1 < n), corner, inv_m, strat_axes,
                        bins, grid, train_per_sample, train, inv_n, hist, &job, &a);
    }
    if (i < most)
      strata_vegas_draw(base + i, valid & STRATA_MASK(i < n), corner, inv_m, strat_axes, bins,
                        grid, train_per_sample, train, inv_n, hist, &job, &a);

    // Each hypercube's mean and variance (as strata_vegas_flush).
    const STRATA_DLANE cnt = -STRATA_CONVERT(double, a.cnt);
    const STRATA_DLANE c1 = max(cnt, 1.0);
    const STRATA_DLANE mean = a.shift + a.s1 / c1;
    const STRATA_DLANE var = STRATA_DSELECT(
        (STRATA_DLANE)0.0, fmax(a.s2 - a.s1 * a.s1 / c1, 0.0) / (cnt - 1), STRATA_MASK(cnt > 1));
    part_n -= a.cnt;
    part_bad -= a.bad;
    part_mean += STRATA_DSELECT((STRATA_DLANE)0.0, mean, STRATA_MASK(cnt > 0));
    const STRATA_DLANE vn = var / c1;
    part_var += STRATA_DSELECT((STRATA_DLANE)0.0, vn, STRATA_MASK(cnt > 1));
    if (want_sigma || cells_per_bin) {
      double sg[STRATA_WIDTH], vl[STRATA_WIDTH], cl[STRATA_WIDTH];
      STRATA_STORE(sqrt(var), sg);
      STRATA_STORE(vn, vl);
      STRATA_STORE(cnt, cl);
      const uint lanes = min((uint)STRATA_WIDTH, H - g * STRATA_WIDTH);
      for (uint l = 0; l < lanes; ++l) {
        if (want_sigma) out_sigma[g * STRATA_WIDTH + l] = sg[l];
        // Hypercubes inside the map's intervals train it on their variance
        // (see strata_vegas_flush).
        if (cells_per_bin && train && cl[l] > 1)
          for (int d = 0; d < STRATA_UDIMS; ++d) hist[d * bins + cell[d * STRATA_WIDTH + l]] += vl[l];
      }
    }
  }
  double pm[STRATA_WIDTH], pv[STRATA_WIDTH];
  int pn[STRATA_WIDTH], pb[STRATA_WIDTH];
  STRATA_STORE(part_mean, pm);
  STRATA_STORE(part_var, pv);
  STRATA_STORE(part_n, pn);
  STRATA_STORE(part_bad, pb);
  double sm = 0, sv = 0;
  uint sn = 0, sb = 0;
  for (int l = 0; l < STRATA_WIDTH; ++l) {
    sm += pm[l];
    sv += pv[l];
    sn += (uint)pn[l];
    sb += (uint)pb[l];
  }
  out_parts[2 * gid] = sm;
  out_parts[2 * gid + 1] = sv;
  out_part_counts[2 * gid] = sn;
  out_part_counts[2 * gid + 1] = sb;
}
