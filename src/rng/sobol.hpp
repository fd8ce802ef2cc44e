#pragma once
// Sobol' points with Joe and Kuo's direction numbers (new-joe-kuo-6.21201,
// the first 1024 dimensions, in data/new-joe-kuo-6.1024.txt), randomized per
// batch by a random linear matrix scramble and a digital shift (Matousek,
// "On the L2-discrepancy for anchored boxes", J. Complexity 14, 1998): every
// batch is an independent replicate whose points are each uniform on the
// unit cube, so the batch means are unbiased and their spread is the error.
//
// Point j of a batch, coordinate d, is the XOR of the scrambled direction
// numbers v'_{d,k} for the set bits k of j, XOR the shift: j in natural
// order, so the first 2^m points of a batch form a (t, m, s)-net.
#include <array>
#include <cstdint>
#include <vector>

namespace strata {

constexpr int kSobolMaxDims = 1024;
constexpr int kSobolBits = 32;

using SobolDirections = std::array<std::uint32_t, kSobolBits>;

// v_{d,k} for d < kSobolMaxDims, as 32-bit fractions (bit 31 is 1/2).
const std::vector<SobolDirections>& sobol_directions();

// Bits of the index a batch of `batch` points needs.
int sobol_index_bits(std::uint64_t batch);

// The scrambled direction numbers and shift of one batch: for each of `dims`
// coordinates, `bits` words v'_{d,0..bits-1} followed by the shift, appended
// to *out. Random bits come from Philox4x32-10 keyed by the seed, with the
// batch, the coordinate and the job's stream in the counter.
void sobol_scramble(std::uint64_t seed, std::uint32_t stream, std::uint64_t batch, int dims,
                    int bits, std::vector<std::uint32_t>* out);

}  // namespace strata
