// The job, as both entry points (integrate.cl, vegas.cl) see it: its
// arguments, and its weighted integrand at a point of the unit cube through
// the domain and importance the job names.
//
// Defined by the host before this file: DIMS (of the integrand's x),
// STRATA_UDIMS (of the point set's u), STRATA_DOMAIN and STRATA_IMPORTANCE
// (numbers of common/shared.h), STRATA_UNIT_BOX, STRATA_COS_EXPONENT,
// and strata_integrand(), the user's code (with
// strata_pdf() and strata_icdf() for inverse_cdf importance). The job's
// values come as arguments: the RNG key and stream, and `reals` (lower
// bounds and widths per axis, then the real parameters) and `ints` (integer
// parameters).

typedef struct {
  uint key0, key1, stream;
  STRATA_REALS_SPACE strata_scalar* reals;
  __constant long* ints;
  __constant uint* layout;
  __constant double* inv;
  __global const uint* sobol;  // per batch of the launch, per axis: bits words + shift
  uint sobol_bits;
  __global const strata_scalar* table;  // tabulated: per axis, table_bins + 1 edges
  uint table_bins;
} strata_job;

// The job's warp onto its domain, where that is not the box (which the
// lower bounds and widths in `reals` map onto): STRATA_WARP(u, x) writes x
// and gives the weight. The cosine lobe is over the hemisphere (the config
// insists).
#if STRATA_DOMAIN == STRATA_DOMAIN_HEMISPHERE || STRATA_DOMAIN == STRATA_DOMAIN_SPHERE
#if STRATA_IMPORTANCE == STRATA_IMPORTANCE_COSINE
#define STRATA_WARP(u, x) strata_warp_cosine(u, x, STRATA_COS_EXPONENT)
#elif STRATA_DOMAIN == STRATA_DOMAIN_HEMISPHERE
#define STRATA_WARP(u, x) strata_warp_hemisphere(u, x)
#else
#define STRATA_WARP(u, x) strata_warp_sphere(u, x)
#endif
#elif STRATA_DOMAIN == STRATA_DOMAIN_SIMPLEX
#define STRATA_WARP(u, x) strata_warp_simplex(u, x, DIMS)
#endif

#if STRATA_COMPONENTS == 1
// The weighted integrand at the point u of the unit cube: the domain's map
// (or the importance warp) from u to x, then f(x) times the weight.
STRATA_INLINE real strata_value(real* u, const strata_job* job) {
#if STRATA_IMPORTANCE == STRATA_IMPORTANCE_INVERSE_CDF
  // Each axis warped by the user's inverse CDF: x has density prod pdf_d,
  // and the sample is f(x) / p(x).
  real p = 1;
  for (int i = 0; i < DIMS; ++i) {
    const real t = strata_icdf(i, u[i], job->reals, job->ints);
    p *= strata_pdf(i, t, job->reals, job->ints);
    u[i] = t;
  }
  return strata_integrand(u, job->reals, job->ints) / p;
#elif STRATA_IMPORTANCE == STRATA_IMPORTANCE_TABULATED
  // The table's density, table_bins intervals to an axis.
  const real w = strata_warp_tabulated(u, DIMS, (int)job->table_bins, job->table, job->reals,
                                       job->reals + DIMS);
  return strata_integrand(u, job->reals, job->ints) * w;
#elif STRATA_DOMAIN == STRATA_DOMAIN_BOX
#if !STRATA_UNIT_BOX
#if DIMS <= 64
#pragma unroll
#endif
  for (int i = 0; i < DIMS; ++i) u[i] = job->reals[i] + job->reals[DIMS + i] * u[i];
#endif
  return strata_integrand(u, job->reals, job->ints);
#else
  real x[DIMS];
  const real weight = STRATA_WARP(u, x);
  return strata_integrand(x, job->reals, job->ints) * weight;
#endif
}
#else
// The same for an integrand of STRATA_COMPONENTS values, into out: every
// component at the same x, weighed alike. A component the integrand does
// not write stays NaN, so that its samples are counted as not finite
// rather than read from stale memory.
#if STRATA_IMPORTANCE == STRATA_IMPORTANCE_TABULATED
#error "tabulated importance draws from one component's density"
#endif
STRATA_INLINE void strata_values(real* u, const strata_job* job, real* out) {
  for (int k = 0; k < STRATA_COMPONENTS; ++k) out[k] = (real)NAN;
#if STRATA_IMPORTANCE == STRATA_IMPORTANCE_INVERSE_CDF
  real p = 1;
  for (int i = 0; i < DIMS; ++i) {
    const real t = strata_icdf(i, u[i], job->reals, job->ints);
    p *= strata_pdf(i, t, job->reals, job->ints);
    u[i] = t;
  }
  strata_integrand_k(u, out, job->reals, job->ints);
  for (int k = 0; k < STRATA_COMPONENTS; ++k) out[k] /= p;
#elif STRATA_DOMAIN == STRATA_DOMAIN_BOX
#if !STRATA_UNIT_BOX
  for (int i = 0; i < DIMS; ++i) u[i] = job->reals[i] + job->reals[DIMS + i] * u[i];
#endif
  strata_integrand_k(u, out, job->reals, job->ints);
#else
  real x[DIMS];
  const real weight = STRATA_WARP(u, x);
  strata_integrand_k(x, out, job->reals, job->ints);
  for (int k = 0; k < STRATA_COMPONENTS; ++k) out[k] *= weight;
#endif
}
#endif
