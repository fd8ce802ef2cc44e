#include "core/moments.hpp"

namespace strata {

void Moments::merge(const Moments& b) {
  if (b.n == 0) return;
  if (n == 0) {
    *this = b;
    return;
  }
  const double total = n + b.n;
  const double d = b.mean - mean;
  // The mean moves by d * nb / n: written this way it stays accurate when one
  // part is far smaller than the other (no (na*ma + nb*mb)/n cancellation).
  mean += d * (b.n / total);
  m2 += b.m2 + d * d * (n * (b.n / total));
  n = total;
}

void Moments::add(double x) { merge(Moments{1.0, x, 0.0}); }

}  // namespace strata
