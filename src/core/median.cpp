#include "core/median.hpp"

#include <algorithm>
#include <cmath>

namespace strata {

double median_of_positive(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double y) { return !(y > 0) || !std::isfinite(y); }),
          v.end());
  if (v.empty()) return NAN;
  const std::size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + h, v.end());
  if (v.size() % 2) return v[h];
  return (*std::max_element(v.begin(), v.begin() + h) + v[h]) / 2;
}

}  // namespace strata
