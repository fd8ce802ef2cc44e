// Lane types. A work-item evaluates STRATA_WIDTH samples at once: 1 in the
// scalar build, 16 (single) or 8 (double) in the vector build, where `real`
// is a vector type and the user's scalar-looking integrand runs on a whole
// AVX-512 register. PoCL only vectorizes across work-items when nothing in the
// loop is a call, so explicit lanes are what make a CPU device fast.
//
// Defined by the host before this file: STRATA_WIDTH, STRATA_DOUBLE.

// Every kernel function is STRATA_INLINE: without always_inline PoCL keeps
// some as calls, and the vectorizer gives up on the whole sample loop.
#define STRATA_INLINE inline __attribute__((always_inline))
// Where a job's reals live: the constant buffer, or (a grid's rows of
// reals, which may outgrow it) global memory.
#ifndef STRATA_REALS_SPACE
#define STRATA_REALS_SPACE __constant
#endif
#define STRATA_CAT_(a, b) a##b
#define STRATA_CAT(a, b) STRATA_CAT_(a, b)
#if STRATA_WIDTH == 1
#define STRATA_V(T) T
#else
#define STRATA_V(T) STRATA_CAT(T, STRATA_WIDTH)
#endif
#define STRATA_CONVERT(T, x) STRATA_CAT(convert_, STRATA_V(T))(x)
#define STRATA_AS(T, x) STRATA_CAT(as_, STRATA_V(T))(x)

#define STRATA_ULANE STRATA_V(uint)
#define STRATA_ILANE STRATA_V(int)
#define STRATA_LLANE STRATA_V(long)
#define STRATA_FLANE STRATA_V(float)
#define STRATA_DLANE STRATA_V(double)

// Doubles are needed in both precisions: moments accumulate in double.
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#if STRATA_DOUBLE
#define STRATA_REAL_T double
#else
#define STRATA_REAL_T float
#endif
typedef STRATA_REAL_T strata_scalar;
typedef STRATA_V(STRATA_REAL_T) real;

// Scalar comparisons give 1 for true, vector ones give -1 (all bits set).
// STRATA_MASK turns either into an int lane mask of -1/0, which is what
// select() and the counting below expect.
#if STRATA_WIDTH == 1
#define STRATA_MASK(c) (-(int)((c) != 0))
#define STRATA_ANY(c) ((c) != 0)
#define STRATA_ALL_SET(c) ((c) != 0)
#define STRATA_IOTA 0u
#else
#define STRATA_MASK(c) STRATA_CONVERT(int, c)
// On masks of -1 / 0 lanes, whether any lane is set. Clang's reduction
// becomes one mask test on AVX-512 (ktestw), where PoCL's any() tests the
// lanes one by one.
#if defined(__has_builtin)
#if __has_builtin(__builtin_reduce_or)
#define STRATA_ANY(c) (__builtin_reduce_or(c) != 0)
#endif
#endif
#ifndef STRATA_ANY
#define STRATA_ANY(c) any(c)
#endif
// Whether every lane of a mask is set.
#define STRATA_ALL_SET(c) (!STRATA_ANY(~(c)))
#if STRATA_WIDTH == 8
#define STRATA_IOTA ((uint8)(0, 1, 2, 3, 4, 5, 6, 7))
#elif STRATA_WIDTH == 16
#define STRATA_IOTA ((uint16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#else
#error "STRATA_WIDTH must be 1, 8 or 16"
#endif
#endif

// select() on `real` needs a mask of the same element size.
#if STRATA_DOUBLE
#define STRATA_RSELECT(a, b, m) select(a, b, STRATA_CONVERT(long, m))
#else
#define STRATA_RSELECT(a, b, m) select(a, b, m)
#endif
#define STRATA_DSELECT(a, b, m) select(a, b, STRATA_CONVERT(long, m))

// Lane l of the result is p[idx lane l]. Built from the components rather
// than through a private array, whose scalar stores would stall the vector
// load that reads them back.
// STRATA_GATHER_AS makes a lane vector of type T (STRATA_V of the pointee).
#if STRATA_WIDTH == 1
#define STRATA_GATHER_AS(T, p, i) ((p)[i])
#elif STRATA_WIDTH == 8
#define STRATA_GATHER_AS(T, p, i)                                                     \
  ((T)((p)[(i).s0], (p)[(i).s1], (p)[(i).s2], (p)[(i).s3], (p)[(i).s4], (p)[(i).s5], \
       (p)[(i).s6], (p)[(i).s7]))
#else
#define STRATA_GATHER_AS(T, p, i)                                                     \
  ((T)((p)[(i).s0], (p)[(i).s1], (p)[(i).s2], (p)[(i).s3], (p)[(i).s4], (p)[(i).s5], \
       (p)[(i).s6], (p)[(i).s7], (p)[(i).s8], (p)[(i).s9], (p)[(i).sa], (p)[(i).sb], \
       (p)[(i).sc], (p)[(i).sd], (p)[(i).se], (p)[(i).sf]))
#endif
#define STRATA_GATHER(p, i) STRATA_GATHER_AS(real, p, i)

#if STRATA_WIDTH == 1
#define STRATA_STORE(v, p) (*(p) = (v))
#define STRATA_LOAD(p) (*(p))
#else
#define STRATA_STORE(v, p) STRATA_CAT(vstore, STRATA_WIDTH)(v, 0, p)
#define STRATA_LOAD(p) STRATA_CAT(vload, STRATA_WIDTH)(0, p)
#endif
