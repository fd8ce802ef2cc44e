#include "core/fit.hpp"

#include <cmath>

namespace strata {

SlopeFit fit_loglog(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
    if (x[i] > 0 && y[i] > 0 && std::isfinite(x[i]) && std::isfinite(y[i])) {
      lx.push_back(std::log10(x[i]));
      ly.push_back(std::log10(y[i]));
    }
  SlopeFit f;
  f.points = lx.size();
  const double n = static_cast<double>(lx.size());
  if (lx.size() < 2) {
    f.slope = f.slope_stderr = f.intercept = NAN;
    return f;
  }
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    mx += lx[i] / n;
    my += ly[i] / n;
  }
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    sxx += (lx[i] - mx) * (lx[i] - mx);
    sxy += (lx[i] - mx) * (ly[i] - my);
  }
  if (!(sxx > 0)) {
    f.slope = f.slope_stderr = f.intercept = NAN;
    return f;
  }
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  // The textbook standard error of a least-squares slope: residual variance
  // on n - 2 degrees of freedom over the spread of x.
  double rss = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    const double r = ly[i] - (f.intercept + f.slope * lx[i]);
    rss += r * r;
  }
  f.slope_stderr = lx.size() > 2 ? std::sqrt(rss / (n - 2) / sxx) : NAN;
  return f;
}

}  // namespace strata
