// vegas: one iteration of VEGAS+ (Lepage, J. Comput. Phys. 439 (2021)
// 110386). The host cuts the y cube into STRATA_UDIMS-dimensional
// hypercubes, nstrat to an axis, and gives hypercube h the samples
// start[h] .. start[h+1]-1 of the iteration; sample j's uniforms are Philox
// at index first_sample + j, as in plain sampling. In its hypercube they
// place y, the packed map (`grid`) turns y into u with Jacobian J, and the
// value f(x(u)) J is what the estimator averages.
//
// Hypercubes, not samples, fill the lanes: lane l of a group of W holds one
// hypercube and draws its samples in order, so its sums stay in registers
// and its cell is found once. A lane whose hypercube has fewer samples than
// the group's first idles for the rest, so groups hold hypercubes of about
// equal counts:
// - an even allocation (listed = 0): hypercube h has k + (h < r) samples
//   and starts at h k + min(h, r), group g is hypercubes gW .. gW+W-1, and
//   part p the groups p * groups_per_part onwards; no tables.
// - an adaptive one (listed = 1): the host sorts the hypercubes by count
//   (`order`, largest first), gives their first samples and counts by
//   position in that order (`start`, `count`), cuts the order into groups
//   (`groups`: the group's first position, and in the top bit whether it is
//   one large hypercube, whose samples then fill all lanes) and the groups
//   into parts (`part_first`).
// Work-item p runs part first_part + p. It writes each hypercube's sigma
// (the spread of its values, for the next allocation) when asked, and for
// its part the sums of its hypercubes' means and of var_h / n_h, its finite
// and nonfinite counts, and a histogram per axis of the map's training data
// by interval. Parts are made by the host, so the bits never depend on the
// work-group size. Defined by the host before this file, with job.cl:
// everything job.cl needs.

// What an iteration trains the map on (kernel argument `train`, one of
// common/shared.h's STRATA_TRAIN_*): nothing (the last iteration, after which
// the map is not refined), the VEGAS rule, or |f J| (a tabulation pilot).
// When hypercubes are finer than the map's intervals (cells_per_bin > 0,
// each lying inside one interval per axis) the VEGAS rule trains on their
// variance, as GSL's VEGAS does in its stratified mode: the intervals then
// gather where stratification still leaves variance, rather than where f^2
// is large. The variance of f J in the hypercube, not of its mean: the
// weight of a hypercube must not fall because the allocation gave it more
// samples. Otherwise each sample's (f J)^2 trains it.

// Lane-wise shifted sums (as in common/moments.cl: accumulating v - K with K the
// lane's first finite value keeps the variance free of cancellation), with
// negated counts (masks are -1).
typedef struct {
  STRATA_DLANE shift, s1, s2;
  STRATA_ILANE cnt, bad;
} strata_vegas_acc;

// a / b lane by lane, for a < 2^20: the float quotient is off by at most
// one, which the remainder corrects (integer division does not vectorize).
STRATA_INLINE STRATA_ULANE strata_vegas_quotient(STRATA_ULANE a, uint b, float inv_b) {
  const STRATA_ULANE q = STRATA_CONVERT(uint, STRATA_CONVERT(float, a) * inv_b);
  const STRATA_ILANE r = STRATA_AS(int, a - q * b);
  return q - STRATA_AS(uint, STRATA_MASK(r >= (int)b)) + STRATA_AS(uint, STRATA_MASK(r < 0));
}

// Each lane's cell of hypercube h on every stratified axis, as a real: the
// digits of h in base nstrat (h < 2^20). And, when hypercubes lie inside
// the map's intervals (per_bin of them to one), the interval of each.
STRATA_INLINE void strata_vegas_corner(STRATA_ULANE h, uint nstrat, uint strat_axes, uint per_bin,
                                       real* corner, int* cell) {
  const float inv_mf = 1.0f / (float)nstrat;
  const float inv_cf = per_bin ? 1.0f / (float)per_bin : 0.0f;
  for (int d = 0; d < STRATA_UDIMS; ++d) {
    if (d >= (int)strat_axes) break;
    const STRATA_ULANE q = strata_vegas_quotient(h, nstrat, inv_mf);
    const STRATA_ULANE digit = h - q * nstrat;
    corner[d] = STRATA_CONVERT(STRATA_REAL_T, digit);
    if (per_bin)
      STRATA_STORE(STRATA_AS(int, strata_vegas_quotient(digit, per_bin, inv_cf)),
                   cell + d * STRATA_WIDTH);
    h = q;
  }
}

// Interval b of axis d of the packed map: its lower edge and width.
STRATA_INLINE void strata_vegas_interval(__global const ulong* grid, int d, uint bins,
                                         STRATA_ILANE b, real* lo, real* width) {
  const strata_scalar unit = (strata_scalar)STRATA_VEGAS_EDGE_UNIT;
  const STRATA_WLANE g = STRATA_GATHER_AS(STRATA_WLANE, grid + (ulong)d * bins, b);
  *lo = STRATA_CONVERT(STRATA_REAL_T, STRATA_CONVERT(uint, g)) * unit;
  *width = STRATA_CONVERT(STRATA_REAL_T, STRATA_CONVERT(uint, g >> 32)) * unit;
}

// One sample per lane: uniforms at `index`, placed in the lane's cell,
// through the packed map, f J accumulated where `active`, and, when the map
// trains per sample, its training data (weighted by the lane's 1/n).
// When the lane's hypercube lies inside one interval per axis (`inside`,
// those intervals `cell`), its map is affine there, u -> offset + slope u,
// with the hypercube's Jacobian `jac_h`: no lookup per sample.
STRATA_INLINE void strata_vegas_draw(STRATA_WLANE index, STRATA_ILANE active, const real* corner,
                                     strata_scalar inv_m, uint strat_axes, uint bins,
                                     __global const ulong* grid, uint inside, const int* cell,
                                     const real* offset, const real* slope, STRATA_DLANE jac_h,
                                     uint train_per_sample, uint train, STRATA_DLANE inv_n,
                                     __global double* hist, const strata_job* job,
                                     strata_vegas_acc* a) {
  const strata_scalar fbins = (strata_scalar)bins;
  real u[STRATA_UDIMS];
  int bin[STRATA_UDIMS * STRATA_WIDTH];
  strata_uniforms32(u, index, job->key0, job->key1, job->stream);
  STRATA_DLANE jac = jac_h;
#if STRATA_UDIMS <= 64
#pragma unroll
#endif
  for (int d = 0; d < STRATA_UDIMS; ++d) {
    if (inside) {
      u[d] = fmin(fma(slope[d], u[d], offset[d]), (real)STRATA_ONE_BELOW);
      continue;
    }
    const real y = d < (int)strat_axes ? (corner[d] + u[d]) * inv_m : u[d];
    const real t = y * fbins;
    const STRATA_ILANE b = min(STRATA_CONVERT(int, t), (int)bins - 1);
    if (train_per_sample) STRATA_STORE(b, bin + d * STRATA_WIDTH);
    real lo, width;
    strata_vegas_interval(grid, d, bins, b, &lo, &width);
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
        for (int d = 0; d < STRATA_UDIMS; ++d)
          hist[d * bins + (inside ? cell : bin)[d * STRATA_WIDTH + l]] += w[l];
  }
}

// A hypercube's results: its part's sums, its sigma (when asked), and its
// variance as training data (cells_per_bin > 0). Lanes past the hypercubes
// have cnt 0 and write nothing.
STRATA_INLINE void strata_vegas_end(STRATA_ULANE h, STRATA_DLANE cnt, STRATA_DLANE mean,
                                    STRATA_DLANE m2, STRATA_ILANE valid, uint want_sigma,
                                    uint cells_per_bin, const int* cell, uint bins,
                                    __global double* hist, __global double* out_sigma,
                                    STRATA_DLANE* part_mean, STRATA_DLANE* part_var) {
  const STRATA_DLANE var = STRATA_DSELECT((STRATA_DLANE)0.0, m2 / (cnt - 1), STRATA_MASK(cnt > 1));
  const STRATA_DLANE vn = var / max(cnt, 1.0);
  *part_mean += STRATA_DSELECT((STRATA_DLANE)0.0, mean, STRATA_MASK(cnt > 0));
  *part_var += STRATA_DSELECT((STRATA_DLANE)0.0, vn, STRATA_MASK(cnt > 1));
  // Each only when asked: the square root and the lane stores cost a
  // training iteration time (docs/PERFORMANCE.md).
  if (want_sigma) {
    uint hl[STRATA_WIDTH];
    int ok[STRATA_WIDTH];
    double sg[STRATA_WIDTH];
    STRATA_STORE(h, hl);
    STRATA_STORE(valid, ok);
    STRATA_STORE(sqrt(var), sg);
    for (int l = 0; l < STRATA_WIDTH; ++l)
      if (ok[l]) out_sigma[hl[l]] = sg[l];
  }
  if (cells_per_bin) {
    // Lanes past the hypercubes have cnt 0, so vn 0, and add nothing.
    double vl[STRATA_WIDTH];
    STRATA_STORE(STRATA_DSELECT((STRATA_DLANE)0.0, var, STRATA_MASK(cnt > 1)), vl);
    for (int l = 0; l < STRATA_WIDTH; ++l)
      if (vl[l] != 0)
        for (int d = 0; d < STRATA_UDIMS; ++d) hist[d * bins + cell[d * STRATA_WIDTH + l]] += vl[l];
  }
}

__kernel void strata_vegas(ulong first_sample, uint first_part, uint parts, uint nstrat,
                           uint strat_axes, uint bins, uint want_sigma, uint train, uint key0,
                           uint key1, uint stream, uint H, uint listed, uint k, uint r,
                           uint groups_per_part, STRATA_REALS_SPACE strata_scalar* reals,
                           __constant long* ints, __global const ulong* grid,
                           __global const uint* order, __global const uint* start,
                           __global const uint* count, __global const uint* groups,
                           __global const uint* part_first, __global double* out_sigma,
                           __global double* out_parts, __global uint* out_part_counts,
                           __global double* out_hist) {
  const uint gid = get_global_id(0);
  if (gid >= parts) return;
  const uint part = first_part + gid;
  const strata_job job = {key0, key1, stream, reals, ints, 0, 0, 0, 0, 0, 0};
  const STRATA_ULANE iota = STRATA_IOTA;
  __global double* hist = out_hist + (ulong)gid * STRATA_UDIMS * bins;
  for (uint i = 0; i < STRATA_UDIMS * bins; ++i) hist[i] = 0;
  // Hypercubes inside the map's intervals: per_bin of them to an interval.
  // Then the VEGAS rule trains on their variances (cells_per_bin).
  const uint per_bin =
      strat_axes == STRATA_UDIMS && nstrat >= bins && nstrat % bins == 0 ? nstrat / bins : 0;
  const uint cells_per_bin = train == STRATA_TRAIN_VEGAS ? per_bin : 0;
  const uint train_per_sample = train && !cells_per_bin;
  const strata_scalar inv_m = (strata_scalar)1 / (strata_scalar)nstrat;

  // The part's sums, lane by lane over its groups, then across the lanes.
  STRATA_DLANE part_mean = 0, part_var = 0;
  STRATA_ILANE part_n = 0, part_bad = 0;
  uint g_begin, g_end;
  if (listed) {
    g_begin = part_first[part];
    g_end = part_first[part + 1];
  } else {
    g_begin = part * groups_per_part;
    g_end = min((H + STRATA_WIDTH - 1) / STRATA_WIDTH, g_begin + groups_per_part);
  }
  real corner[STRATA_UDIMS];
  int cell[STRATA_UDIMS * STRATA_WIDTH];
  for (uint g = g_begin; g < g_end; ++g) {
    const uint desc = listed ? groups[g] : g * STRATA_WIDTH;
    const uint q = desc & 0x7fffffffu;
    const uint alone = desc >> 31;
    const STRATA_ULANE pos = q + iota;
    // Per lane: its hypercube h, that one's first sample s and count n, and
    // the lane's first sample p0 in it and its stride; the trips the group
    // makes, two draws a trip, whose chains (Philox rounds, the map, the
    // integrand) overlap in the core.
    STRATA_ULANE h, s, n, p0;
    uint stride, trips;
    STRATA_ILANE valid;
    if (alone) {
      // One large hypercube in every lane, its samples in order.
      h = (STRATA_ULANE)order[q];
      s = (STRATA_ULANE)start[q];
      n = (STRATA_ULANE)count[q];
      p0 = iota;
      stride = STRATA_WIDTH;
      trips = (count[q] + 2 * STRATA_WIDTH - 1) / (2 * STRATA_WIDTH);
      valid = STRATA_MASK(iota == 0);  // its results go to lane 0
    } else {
      valid = STRATA_MASK(pos < H);
      if (listed) {
        // Tables by position, padded with W zeros past the end.
        h = STRATA_LOAD(order + q);
        s = STRATA_LOAD(start + q);
        n = STRATA_LOAD(count + q);
      } else {
        h = pos;
        s = h * k + min(h, (STRATA_ULANE)r);
        n = select((STRATA_ULANE)0, k - STRATA_AS(uint, STRATA_MASK(h < r)),
                   STRATA_AS(uint, valid) != 0);
      }
      p0 = 0;
      stride = 1;
      // The group's largest count is its first lane's: the order is by
      // count, largest first.
      uint nl[STRATA_WIDTH];
      STRATA_STORE(n, nl);
      trips = (nl[0] + 1) / 2;
    }
    const STRATA_DLANE inv_n = (STRATA_DLANE)1.0 / STRATA_CONVERT(double, max(n, 1u));
    strata_vegas_corner(h, nstrat, strat_axes, per_bin, corner, cell);
    strata_vegas_acc a = {0, 0, 0, 0, 0};
    const STRATA_WLANE base = first_sample + STRATA_CONVERT(ulong, s);
    STRATA_ULANE p = p0;
    // Inside one interval per axis: the affine map of the hypercube.
    real offset[STRATA_UDIMS], slope[STRATA_UDIMS];
    STRATA_DLANE jac_h = 1;
    if (per_bin) {
      const strata_scalar scale = inv_m * (strata_scalar)bins;
      for (int d = 0; d < STRATA_UDIMS; ++d) {
        const STRATA_ILANE b = STRATA_LOAD(cell + d * STRATA_WIDTH);
        real lo, width;
        strata_vegas_interval(grid, d, bins, b, &lo, &width);
        // y = (corner + u) / m, t = y bins, u' = lo + width (t - b).
        slope[d] = width * scale;
        offset[d] = lo + width * (corner[d] * scale - STRATA_CONVERT(STRATA_REAL_T, b));
        jac_h *= STRATA_CONVERT(double, width) * (double)bins;
      }
    }
    for (uint t = 0; t < trips; ++t, p += 2 * stride) {
      strata_vegas_draw(base + STRATA_CONVERT(ulong, p), STRATA_MASK(p < n), corner, inv_m,
                        strat_axes, bins, grid, per_bin, cell, offset, slope, jac_h,
                        train_per_sample, train, inv_n, hist, &job, &a);
      const STRATA_ULANE p1 = p + stride;
      strata_vegas_draw(base + STRATA_CONVERT(ulong, p1), STRATA_MASK(p1 < n), corner, inv_m,
                        strat_axes, bins, grid, per_bin, cell, offset, slope, jac_h,
                        train_per_sample, train, inv_n, hist, &job, &a);
    }

    STRATA_DLANE cnt, mean, m2;
    if (alone) {
      // The lanes' sums merged in lane order, into lane 0.
      double c, mc, m2c;
      strata_merge_lanes(-a.cnt, a.shift, a.s1, a.s2, STRATA_MERGE_PRODUCT, &c, &mc, &m2c);
      int bad_l[STRATA_WIDTH];
      STRATA_STORE(a.bad, bad_l);
      int bad = 0;
      for (int l = 0; l < STRATA_WIDTH; ++l) bad += bad_l[l];
      part_n -= valid & (int)c;
      part_bad += valid & bad;
      cnt = STRATA_DSELECT((STRATA_DLANE)0.0, (STRATA_DLANE)c, valid);
      mean = (STRATA_DLANE)mc;
      m2 = (STRATA_DLANE)m2c;
    } else {
      // Each hypercube's count, mean and sum of squared deviations.
      cnt = -STRATA_CONVERT(double, a.cnt);
      const STRATA_DLANE c1 = max(cnt, 1.0);
      mean = a.shift + a.s1 / c1;
      m2 = fmax(a.s2 - a.s1 * a.s1 / c1, 0.0);
      part_n += a.cnt;
      part_bad += a.bad;
    }
    strata_vegas_end(h, cnt, mean, m2, valid, want_sigma, cells_per_bin, cell, bins, hist,
                     out_sigma, &part_mean, &part_var);
  }
  double pm[STRATA_WIDTH], pv[STRATA_WIDTH];
  int pn[STRATA_WIDTH], pb[STRATA_WIDTH];
  STRATA_STORE(part_mean, pm);
  STRATA_STORE(part_var, pv);
  STRATA_STORE(part_n, pn);
  STRATA_STORE(part_bad, pb);
  double sm = 0, sv = 0;
  int sn = 0, sb = 0;
  for (int l = 0; l < STRATA_WIDTH; ++l) {
    sm += pm[l];
    sv += pv[l];
    sn += pn[l];
    sb += pb[l];
  }
  // Counts were kept negated (masks are -1).
  out_parts[2 * gid] = sm;
  out_parts[2 * gid + 1] = sv;
  out_part_counts[2 * gid] = (uint)(-sn);
  out_part_counts[2 * gid + 1] = (uint)(-sb);
}
