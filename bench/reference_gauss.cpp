// reference_gauss.cpp -- native OpenMP reference for the strata speed benchmark.
//
// Computes I = ∫_[0,1]^8 exp(-Σ_i (A (x_i - U))^2) dx,  A = 5, U = 0.5,
// by plain Monte Carlo (exact value ≈ 2.4855658e-4).
//
// The point of this program is to be the yardstick strata is measured
// against, so it has to be the loop a competent person would write by hand:
// float integrand with expf, double accumulation, all cores via OpenMP, an
// inner loop the compiler can vectorise (including libmvec's vector expf),
// and the same kind of random numbers as strata's plain sampler
// (Philox4x32-10, two blocks of four words per 8-d sample, top bits of each
// word to a float), so that the two do the same work per sample.
//
// The stream word is 0 here, where strata puts a hash of the job name, so
// the two estimates agree statistically, not bit for bit; the work per
// sample is the same. (With stream 0x2196398a, strata's value for
// "bench-gauss-8d", this program reproduces strata's estimate to about 8
// digits -- a cross-check of both Philox implementations.)
//
// Usage: reference_gauss [samples] [seed]     (defaults 2^30 and 1)
// Prints one JSON line:
//   {"samples":N,"estimate":E,"stderr":S,"seconds":T,"samples_per_second":R}
// where T is the wall time of the sampling loop only (not start-up / KAT).
//
// Build: g++ -O3 -march=native -ffast-math -fopenmp reference_gauss.cpp

#include <omp.h>

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace {

constexpr int kDims = 8;
constexpr float kA = 5.0f;
constexpr float kU = 0.5f;

// ---------------------------------------------------------------------------
// Philox4x32-10 (Salmon, Moraes, Dror, Shaw, "Parallel random numbers: as
// easy as 1, 2, 3", SC'11), written from the paper's description.
//
// A counter-based generator: output = bijection(counter, key).  That is what
// lets every sample i be generated independently, in any order, on any
// thread or SIMD lane, with no generator state to carry -- exactly what a
// parallel-for over samples (or an OpenCL work-item per sample) needs.
// ---------------------------------------------------------------------------

constexpr uint32_t kPhiloxM0 = 0xD2511F53u;  // multiplies word 0
constexpr uint32_t kPhiloxM1 = 0xCD9E8D57u;  // multiplies word 2
constexpr uint32_t kPhiloxW0 = 0x9E3779B9u;  // Weyl key increment (golden ratio)
constexpr uint32_t kPhiloxW1 = 0xBB67AE85u;  // Weyl key increment (sqrt(3)-1)

struct U32x4 {
    uint32_t v[4];
};

// Each 32-bit Philox word is carried in a uint64_t whose upper half is kept
// zero.  Why: the round needs the full 32x32->64 product.  Written with
// uint32_t words, GCC 12 (AVX-512) vectorises that as "zero-extend 16 lanes
// to two 8x64-bit vectors, vpmullq, shift, then shuffle back to 16x32-bit"
// every round, and the widen/narrow shuffles dominate.  With the words
// already in 64-bit lanes the product is one vpmullq per 8 lanes and the
// hi/lo halves are a shift and a mask -- no shuffles.  Measured on a 2-core
// AVX-512 AMD EPYC (Zen 4 class), GCC 12: ~3.0e8 -> ~4.8e8 samples/s with
// bit-identical results.  (A hand-written AVX-512 intrinsics version using
// the vpmuludq even/odd-lane trick was slower there, ~4.0e8.)
struct Words {
    uint64_t c0, c1, c2, c3;
};

// One Philox round: two 32x32->64 multiplies, the high halves are XORed with
// the other two words and the round key, the low halves pass through; the
// word permutation is the one from the paper (and Random123).
__attribute__((always_inline)) inline void philox_round(Words& c, uint64_t k0, uint64_t k1) {
    const uint64_t p0 = uint64_t(kPhiloxM0) * c.c0;  // c0 < 2^32: exact 64-bit product
    const uint64_t p1 = uint64_t(kPhiloxM1) * c.c2;
    const uint64_t n0 = (p1 >> 32) ^ c.c1 ^ k0;
    const uint64_t n1 = p1 & 0xffffffffu;
    const uint64_t n2 = (p0 >> 32) ^ c.c3 ^ k1;
    const uint64_t n3 = p0 & 0xffffffffu;
    c = Words{n0, n1, n2, n3};
}

// Ten rounds; the key is bumped by the Weyl constants *between* rounds, so
// round r (0-based) uses key + r*W (mod 2^32).  Constant trip count: GCC
// unrolls it fully at -O3.
__attribute__((always_inline)) inline void philox4x32_10(Words& c, uint32_t key0, uint32_t key1) {
    uint32_t k0 = key0, k1 = key1;  // uint32_t so the Weyl sums wrap mod 2^32
    for (int r = 0; r < 10; ++r) {
        if (r > 0) {
            k0 += kPhiloxW0;
            k1 += kPhiloxW1;
        }
        philox_round(c, k0, k1);
    }
}

// Plain 32-bit interface, used by the self-test; it runs the very same code
// the sampling loop inlines, so the KAT really checks what is benchmarked.
U32x4 philox4x32_10(U32x4 ctr, uint32_t k0, uint32_t k1) {
    Words c{ctr.v[0], ctr.v[1], ctr.v[2], ctr.v[3]};
    philox4x32_10(c, k0, k1);
    return U32x4{{uint32_t(c.c0), uint32_t(c.c1), uint32_t(c.c2), uint32_t(c.c3)}};
}

// Known-answer test against Random123's published vectors (kat_vectors,
// philox4x32 with 10 rounds).  A silent mistake in the generator would still
// give a plausible-looking estimate, so we refuse to run rather than
// benchmark something that is not Philox.
bool philox_self_test() {
    struct Kat {
        U32x4 ctr;
        uint32_t key[2];
        U32x4 expect;
    };
    static const Kat kats[] = {
        {{{0x00000000u, 0x00000000u, 0x00000000u, 0x00000000u}},
         {0x00000000u, 0x00000000u},
         {{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u}}},
        {{{0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu}},
         {0xffffffffu, 0xffffffffu},
         {{0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu}}},
        {{{0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u}},
         {0xa4093822u, 0x299f31d0u},
         {{0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u}}},
    };
    bool ok = true;
    for (const Kat& k : kats) {
        const U32x4 got = philox4x32_10(k.ctr, k.key[0], k.key[1]);
        for (int j = 0; j < 4; ++j) {
            if (got.v[j] != k.expect.v[j]) {
                std::fprintf(stderr,
                             "reference_gauss: Philox4x32-10 KAT failed: word %d got %08" PRIx32
                             " expected %08" PRIx32 "\n",
                             j, got.v[j], k.expect.v[j]);
                ok = false;
            }
        }
    }
    return ok;
}

// 32-bit word -> float uniform in the open interval (0, 1): the top 23 bits
// plus half a step, (k + 1/2) 2^-23, the same mapping as strata's single
// precision (with 24 bits the top value 1 - 2^-25 would round to 1.0f). The
// value fits in 24 bits, so a signed conversion is exact and maps to the
// plain vcvtdq2ps/vcvtqq2ps.
__attribute__((always_inline)) inline float to_uniform(uint64_t w) {
    return float(int32_t(w >> 9)) * 0x1p-23f + 0x1p-24f;
}

// The integrand at sample index i, given its two 32-bit halves.
// Sample i uses counter (lo32(i), hi32(i), block, stream=0) with block 0
// giving dims 0-3 and block 1 giving dims 4-7; key = (lo32(seed), hi32(seed)).
__attribute__((always_inline)) inline float sample(uint32_t ilo, uint32_t ihi, uint32_t k0,
                                                   uint32_t k1) {
    constexpr uint32_t kStream = 0;
    Words a{ilo, ihi, 0, kStream};  // block 0 -> x[0..3]
    Words b{ilo, ihi, 1, kStream};  // block 1 -> x[4..7]
    philox4x32_10(a, k0, k1);
    philox4x32_10(b, k0, k1);
    const uint64_t w[kDims] = {a.c0, a.c1, a.c2, a.c3, b.c0, b.c1, b.c2, b.c3};
    float s = 0.0f;
    for (int d = 0; d < kDims; ++d) {
        const float t = kA * (to_uniform(w[d]) - kU);
        s += t * t;
    }
    // Inside an "omp simd" loop with -ffast-math, glibc's <math.h> declares
    // expf as a SIMD function, so this becomes a call to libmvec's
    // _ZGVeN16v_expf (16 lanes per call).
    return expf(-s);
}

bool parse_u64(const char* text, uint64_t& out) {
    errno = 0;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(text, &end, 0);
    if (errno != 0 || end == text || *end != '\0' || text[0] == '-') return false;
    out = v;
    return true;
}

// Samples per work item of the parallel loop.  A multiple of the SIMD width
// and a divisor of 2^32, so every block lies within one value of hi32(i)
// and the inner loop only has to step a 32-bit counter.  4096 samples is
// ~20 us of work on one core: small enough to balance across threads, large
// enough that OpenMP's per-block overhead is invisible, and its 16 KiB float
// buffer (below) fits in L1.
constexpr uint64_t kBlock = 4096;

}  // namespace

int main(int argc, char** argv) {
    uint64_t n = uint64_t(1) << 30;
    uint64_t seed = 1;
    if (argc > 3 || (argc > 1 && !parse_u64(argv[1], n)) ||
        (argc > 2 && !parse_u64(argv[2], seed)) || n < 2) {
        std::fprintf(stderr, "usage: %s [samples>=2] [seed]\n", argv[0]);
        return 2;
    }
    if (!philox_self_test()) return 1;

    const uint32_t k0 = uint32_t(seed);
    const uint32_t k1 = uint32_t(seed >> 32);
    const uint64_t nblocks = (n + kBlock - 1) / kBlock;

    // Start the OpenMP thread team before the clock starts, so "seconds" is
    // the sampling loop itself and not libgomp's one-off thread creation
    // (the whole-process time, which bench/speed.sh measures, includes it).
#pragma omp parallel
    {
    }

    double sum = 0.0, sumsq = 0.0;
    const double t0 = omp_get_wtime();

    // Outer loop over blocks across threads; inside a block, two SIMD loops:
    // the first evaluates the integrand in float into a small buffer, the
    // second sums it in double.  Accumulation is in double because 2^30 float
    // terms summed in float would lose several digits, and the sum of
    // squares feeds the error estimate.  Splitting the loops keeps the
    // float->double widening and the four double accumulators out of the
    // Philox loop, which already uses most of the 32 vector registers; the
    // buffer (16 KiB) stays in L1.  Measured ~2-3% faster than one fused
    // loop with "omp simd reduction" in double; same result bit for bit.
#pragma omp parallel for schedule(static) reduction(+ : sum, sumsq)
    for (uint64_t b = 0; b < nblocks; ++b) {
        const uint64_t first = b * kBlock;
        const uint64_t last = (first + kBlock < n) ? first + kBlock : n;
        const uint32_t count = uint32_t(last - first);
        const uint32_t lo_base = uint32_t(first);
        const uint32_t hi = uint32_t(first >> 32);  // constant across the block

        alignas(64) float f[kBlock];
#pragma omp simd
        for (uint32_t j = 0; j < count; ++j) f[j] = sample(lo_base + j, hi, k0, k1);

        double bs = 0.0, bss = 0.0;
#pragma omp simd reduction(+ : bs, bss)
        for (uint32_t j = 0; j < count; ++j) {
            const double v = f[j];
            bs += v;
            bss += v * v;
        }
        sum += bs;
        sumsq += bss;
    }

    const double seconds = omp_get_wtime() - t0;

    // Domain volume is 1, so the estimate is the sample mean and its
    // standard error is sqrt(sample variance / n).
    const double dn = double(n);
    const double mean = sum / dn;
    double var = (sumsq - dn * mean * mean) / (dn - 1.0);
    if (var < 0.0) var = 0.0;  // guard against rounding when all f are equal
    const double se = std::sqrt(var / dn);

    std::printf(
        "{\"samples\":%" PRIu64 ",\"estimate\":%.9e,\"stderr\":%.9e,\"seconds\":%.6f,"
        "\"samples_per_second\":%.6e}\n",
        n, mean, se, seconds, dn / seconds);
    return 0;
}
