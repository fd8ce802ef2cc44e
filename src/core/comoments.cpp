#include "core/comoments.hpp"

namespace strata {

void merge_comoments(std::vector<double>& c, const double* cb, std::size_t k,
                     const double* mean_a, double na, const double* mean_b, double nb) {
  if (nb == 0) return;
  const double total = na + nb;
  std::size_t q = 0;
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = i + 1; j < k; ++j, ++q) {
      const double b = cb ? cb[q] : 0.0;
      if (na == 0) {
        c[q] = b;
        continue;
      }
      const double di = mean_b[i] - mean_a[i], dj = mean_b[j] - mean_a[j];
      c[q] += b + di * dj * (na * (nb / total));
    }
}

std::vector<double> symmetric_matrix(const std::vector<double>& diagonal,
                                     const std::vector<double>& pairs, double scale) {
  const std::size_t k = diagonal.size();
  std::vector<double> m(k * k, 0.0);
  std::size_t q = 0;
  for (std::size_t i = 0; i < k; ++i) {
    m[i * k + i] = diagonal[i];
    for (std::size_t j = i + 1; j < k; ++j, ++q) m[i * k + j] = m[j * k + i] = pairs[q] * scale;
  }
  return m;
}

}  // namespace strata
