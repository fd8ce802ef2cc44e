#pragma once
// Co-moments of components that share their samples (a vector-valued
// integrand's): C_ij = sum over samples of (x_i - mean_i)(x_j - mean_j) for
// each pair i < j, packed as (0,1), (0,2), .., (0,K-1), (1,2), ... They merge
// pairwise as M2 does (core/moments.hpp), by the update of Chan, Golub and
// LeVeque extended to a pair:
//   C_ij = Ca_ij + Cb_ij + d_i d_j na (nb / n),  d = mean_b - mean_a,
// with a's means from before the merge, so a caller merges the co-moments
// first and the moments after.
#include <cstddef>
#include <vector>

namespace strata {

inline std::size_t component_pairs(std::size_t k) { return k * (k - 1) / 2; }

// Merges part b (na and nb samples; b's co-moments cb, or none for a part
// of one point) into c, given both parts' means of each of the k components.
void merge_comoments(std::vector<double>& c, const double* cb, std::size_t k,
                     const double* mean_a, double na, const double* mean_b, double nb);

// The K x K matrix, row by row, with `diagonal` on its diagonal and each
// packed pair's value times `scale` off it.
std::vector<double> symmetric_matrix(const std::vector<double>& diagonal,
                                     const std::vector<double>& pairs, double scale);

}  // namespace strata
