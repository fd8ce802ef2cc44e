#pragma once
// Least-squares line through (log10 x, log10 y): a convergence slope (-1/2
// for Monte Carlo's error against N) and its standard error.
#include <cstddef>
#include <vector>

namespace strata {

// The slope's standard error is NaN with fewer than 3 points. Points with x
// or y not positive and finite are left out.
struct SlopeFit {
  double slope = 0, slope_stderr = 0, intercept = 0;
  std::size_t points = 0;
};
SlopeFit fit_loglog(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace strata
