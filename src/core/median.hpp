#pragma once
// The median of a set of positive figures (errors, efficiencies), where a
// value that is not positive and finite is no figure: an error of 0 (a
// constant's) or a NaN (none measured) is left out. NaN when none is left.
#include <vector>

namespace strata {

double median_of_positive(std::vector<double> v);

}  // namespace strata
