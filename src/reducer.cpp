#include "strata/reducer.hpp"

#include <cmath>

namespace strata {

void Reducer::add_batch(const Moments& m, std::uint64_t nonfinite) {
  samples_.merge(m);
  if (m.n > 0) {
    batches_.merge(Moments{m.n, m.mean, 0.0});
    ++nonempty_;
  }
  nonfinite_ += nonfinite;
  ++count_;
}

Estimate Reducer::finish(Sampler sampler, double volume) const {
  Estimate e;
  e.batches = count_;
  e.nonfinite = nonfinite_;
  e.used = static_cast<std::uint64_t>(samples_.n);
  const double n = samples_.n;
  e.estimate = volume * samples_.mean;
  double var = 0;  // per-sample, unit cube
  if (sampler == Sampler::Plain) {
    var = n > 1 ? samples_.m2 / (n - 1) : NAN;
  } else {
    // Count only batches that contributed: the weights are their sizes.
    var = nonempty_ > 1 ? batches_.m2 / static_cast<double>(nonempty_ - 1) : NAN;
  }
  e.variance = volume * volume * var;
  e.stderr_ = n > 0 ? std::sqrt(e.variance / n) : NAN;
  // Normal 97.5% quantile.
  constexpr double z = 1.959963984540054;
  e.ci95_lo = e.estimate - z * e.stderr_;
  e.ci95_hi = e.estimate + z * e.stderr_;
  return e;
}

}  // namespace strata
