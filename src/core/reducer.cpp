#include "core/reducer.hpp"

#include <cmath>

namespace strata {

double t975(double dof) {
  constexpr double z = 1.959963984540054;  // normal 97.5% quantile
  if (!(dof >= 1)) return NAN;
  // Exact values (standard tables) where the expansion below is poor.
  if (dof < 1.5) return 12.706204736174707;
  if (dof < 2.5) return 4.302652729749464;
  if (dof < 3.5) return 3.182446305284263;
  if (dof < 4.5) return 2.776445105197793;
  // Cornish-Fisher expansion of Student's t in powers of 1/dof (Abramowitz
  // and Stegun 26.7.5); within 1e-3 of the exact quantile from dof = 5 on.
  const double z2 = z * z, z3 = z2 * z, z5 = z3 * z2, z7 = z5 * z2, z9 = z7 * z2;
  const double g1 = (z3 + z) / 4;
  const double g2 = (5 * z5 + 16 * z3 + 3 * z) / 96;
  const double g3 = (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / 384;
  const double g4 = (79 * z9 + 776 * z7 + 1482 * z5 - 1920 * z3 - 945 * z) / 92160;
  const double v = dof;
  return z + g1 / v + g2 / (v * v) + g3 / (v * v * v) + g4 / (v * v * v * v);
}

void Reducer::add_batch(const Moments& m, std::uint64_t nonfinite, std::uint64_t attempts) {
  s_.attempts += attempts;
  s_.samples.merge(m);
  if (m.n > 0) {
    s_.batches.merge(Moments{m.n, m.mean, 0.0});
    ++s_.nonempty;
  }
  s_.nonfinite += nonfinite;
  ++s_.count;
}

Estimate Reducer::finish(Sampler sampler, double volume) const {
  Estimate e;
  const Moments& samples = s_.samples;
  const std::uint64_t nonempty = s_.nonempty;
  e.batches = s_.count;
  e.nonfinite = s_.nonfinite;
  e.attempts = s_.attempts;
  e.used = static_cast<std::uint64_t>(samples.n);
  const double n = samples.n;
  e.estimate = n > 0 ? volume * samples.mean : NAN;  // no samples, no estimate
  double var = 0;                                    // per-sample, unit cube
  if (sampler == Sampler::Plain) {
    var = n > 1 ? samples.m2 / (n - 1) : NAN;
  } else {
    // Count only batches that contributed: the weights are their sizes.
    var = nonempty > 1 ? s_.batches.m2 / static_cast<double>(nonempty - 1) : NAN;
  }
  e.variance = volume * volume * var;
  e.standard_error = n > 0 ? std::sqrt(e.variance / n) : NAN;
  // The error of a stratified run rests on (batches - 1) degrees of freedom:
  // its interval takes Student's t quantile, not the normal one.
  const double dof = sampler == Sampler::Plain ? n - 1 : static_cast<double>(nonempty) - 1;
  e.ci95_factor = t975(dof);
  e.ci95_lo = e.estimate - e.ci95_factor * e.standard_error;
  e.ci95_hi = e.estimate + e.ci95_factor * e.standard_error;
  return e;
}

}  // namespace strata
