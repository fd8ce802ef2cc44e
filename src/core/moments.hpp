#pragma once
// Running moments (count, mean, M2 = sum of squared deviations) and their
// pairwise merge by the formula of Chan, Golub and LeVeque ("Updating formulae
// and a pairwise algorithm for computing sample variances", 1979):
//   n = na + nb, d = mb - ma, mean = ma + d nb / n, M2 = M2a + M2b + d^2 na nb / n.
// Merging in a fixed order gives fixed bits, which is how strata's results
// stay identical however the work is split.
#include <cstdint>

namespace strata {

struct Moments {
  double n = 0;  // a count, kept in double: exact up to 2^53 samples
  double mean = 0;
  double m2 = 0;

  void merge(const Moments& b);
  void add(double x);  // Welford's update: a merge with a one-point part
  double variance() const { return n > 1 ? m2 / (n - 1) : 0.0; }
};

}  // namespace strata
