// Warps: maps from a point u of the unit cube (uniforms, as from
// common/uniforms.cl) to a point x of a domain, each returning the sample's
// weight, 1 / the density of x (over the domain's own measure, where the
// host multiplies by the domain's size). All are defined in every program,
// whatever its job, so that one kernel may draw from several (a path tracer
// samples a cosine lobe at one bounce and the sphere at the next); what is
// not called costs nothing.

// The unit vector with cos(theta) = z and azimuth 2 pi u1.
STRATA_INLINE void strata_direction(const real z, const real u1, real* x) {
  const real r = sqrt(fmax((real)0, 1 - z * z));
  const real phi = (real)(2.0 * M_PI) * u1;
  x[0] = r * cos(phi);
  x[1] = r * sin(phi);
  x[2] = z;
}

// A unit direction from two uniforms: z = cos(theta) from u[0], the azimuth
// from u[1]. Uniform z is uniform solid angle (Archimedes' hat-box theorem),
// so the weight is 1 and the host multiplies by the domain's 2 pi or 4 pi.
STRATA_INLINE real strata_warp_hemisphere(const real* u, real* x) {
  strata_direction(u[0], u[1], x);
  return 1;
}

STRATA_INLINE real strata_warp_sphere(const real* u, real* x) {
  strata_direction(1 - 2 * u[0], u[1], x);
  return 1;
}

// The cosine lobe about z, p = (n + 1) / (2 pi) cos^n(theta) on the
// hemisphere: z = u^(1 / (n + 1)) by inverse CDF, and weight 1 / p.
// With a constant `exponent` (as every call has) the branch and the
// exponent's arithmetic fold away.
STRATA_INLINE real strata_warp_cosine(const real* u, real* x, const double exponent) {
  real z, w;
  if (exponent == 1) {
    z = sqrt(u[0]);  // the cosine-weighted lobe, without pow
    w = (real)M_PI / z;
  } else {
    // Powers through exp and log, which vectorize (u and z are above 0):
    // z = u^(1/(n+1)) and z^n = u^(n/(n+1)).
    const real lu = log(u[0]);
    z = exp(lu * (real)(1.0 / (exponent + 1.0)));
    w = (real)(2.0 * M_PI / (exponent + 1.0)) * exp(lu * (real)(-exponent / (exponent + 1.0)));
  }
  strata_direction(z, u[1], x);
  return w;
}

// A uniform point of the simplex {x >= 0, sum x <= 1} of n dimensions from
// n + 1 uniforms: normalized exponential spacings E_i = -log(u_i) are uniform
// on the simplex's n + 1 barycentric coordinates (Devroye, "Non-Uniform
// Random Variate Generation", 1986, V.2); the first n of them are the point.
STRATA_INLINE real strata_warp_simplex(const real* u, real* x, const int n) {
  real sum = -log(u[n]);
  for (int i = 0; i < n; ++i) {
    x[i] = -log(u[i]);
    sum += x[i];
  }
  const real inv = 1 / sum;
  for (int i = 0; i < n; ++i) x[i] *= inv;
  return (real)1;
}

// A tabulated separable density (a pilot's): on each of the n axes, `bins`
// intervals of equal probability, their bins + 1 edges in the unit interval
// per axis in `table`. u in interval i lands linearly inside it, where the
// density (over the box) is 1 / (bins * interval * box width), and then in
// the box of corner `lower` and widths `width`. In place: u becomes x.
STRATA_INLINE real strata_warp_tabulated(real* u, const int n, const int bins,
                                         __global const strata_scalar* table,
                                         STRATA_REALS_SPACE strata_scalar* lower,
                                         STRATA_REALS_SPACE strata_scalar* width) {
  real w = 1;
  for (int d = 0; d < n; ++d) {
    const real t = u[d] * (strata_scalar)bins;
    const STRATA_ILANE i = min(STRATA_CONVERT(int, t), bins - 1);
    __global const strata_scalar* e = table + d * (bins + 1);
    const real lo = STRATA_GATHER(e, i), span = STRATA_GATHER(e + 1, i) - lo;
    const real xu = fmin(lo + span * (t - STRATA_CONVERT(STRATA_REAL_T, i)), (real)STRATA_ONE_BELOW);
    w *= span * (strata_scalar)bins * width[d];
    u[d] = lower[d] + width[d] * xu;
  }
  return w;
}

// Rejection from a uniform envelope: candidate x, uniform on the domain, is
// kept with probability pdf(x) / max. Candidate 0 is the sample's own point;
// candidate k >= 1 and every acceptance uniform are Philox draws of the same
// sample index at the block words of common/shared.h (STRATA_TRY_*), apart
// from the point's own.

// Candidate k's uniforms (k >= 1).
STRATA_INLINE void strata_rejection_candidate(real* w, STRATA_WLANE index, uint k0, uint k1,
                                              uint stream, uint k) {
  strata_uniforms_at(w, index, k0, k1, stream, STRATA_TRY_BASE + STRATA_TRY_STRIDE * k);
}

// Candidate k's acceptance uniform.
STRATA_INLINE real strata_rejection_uniform(STRATA_WLANE index, uint k0, uint k1, uint stream,
                                            uint k) {
  return strata_uniform_at(index, k0, k1, stream,
                           STRATA_TRY_BASE + STRATA_TRY_STRIDE * k + STRATA_TRY_ACCEPT);
}

// The lanes (-1) whose candidate, of density p and acceptance uniform a, is
// kept under the envelope `bound` (the largest density).
STRATA_INLINE STRATA_ILANE strata_rejection_keeps(const real a, const strata_scalar bound,
                                                  const real p) {
  return STRATA_MASK(a * bound < p);
}
