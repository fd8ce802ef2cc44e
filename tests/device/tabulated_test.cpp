// Tabulated importance sampling: a pilot run's histogram of |f| per axis,
// mixed with a little of the uniform density and sampled by inverse CDF. On
// the device: analytic integrals within 4 sigma with every point set, zero
// variance when the density has the integrand's shape, honest errors, and
// the gain on a product peak.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "strata/config.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::job_from_toml;
using test::z_score;

// A separable product peak in 4-d, exact prod c (atan(c (1 - w)) + atan(c w)).
const char* kPeak =
    "dims = 4\nintegrand = \"real p = 1; for (int i = 0; i < DIMS; ++i) { real t = x[i] - 0.3; "
    "p *= 1 / (0.01 + t * t); } return p;\"\n";

double peak_exact() { return std::pow(10 * (std::atan(7.0) + std::atan(3.0)), 4); }

Job tabulated_job(const std::string& body, const char* sampler, int seed,
                  std::uint64_t samples = 1 << 20, const char* importance = "") {
  std::ostringstream s;
  s << "[[job]]\nname = \"t\"\nsampler = \"" << sampler << "\"\nsamples = " << samples
    << "\nseed = " << seed << "\nimportance = { method = \"tabulated\"" << importance << " }\n"
    << body;
  return job_from_toml(s.str());
}

TEST(Tabulated, WithinFourSigmaForEveryPointSetAndTenfoldBelowPlain) {
  Job plain = job_from_toml(std::string("[[job]]\nname = \"t\"\nsampler = \"plain\"\nsamples = ") +
                            std::to_string(1 << 20) + "\n" + kPeak);
  const Estimate p = test::integrate(plain);
  for (const char* sampler : {"plain", "stratified", "latin", "sobol"}) {
    const Estimate e = test::integrate(tabulated_job(kPeak, sampler, 1));
    EXPECT_LT(std::abs(z_score(e, peak_exact())), 4) << sampler << ": " << e.estimate;
    EXPECT_LT(e.standard_error * 10, p.standard_error) << sampler;
  }
}

TEST(Tabulated, ZeroVarianceWhenTheDensityHasTheIntegrandsShape) {
  // A step aligned with the 4 pilot intervals, no floor: f / p = 1.5.
  const Estimate e =
      test::integrate(tabulated_job("dims = 1\nintegrand = \"x[0] < 0.25 ? (real)3 : (real)1\"\n",
                                    "plain", 1, 1 << 16, ", bins = 4, floor = 0.0, pilot = 1024"));
  EXPECT_NEAR(e.estimate, 1.5, 1e-12);
  EXPECT_LT(e.standard_error, 1e-12);
}

TEST(Tabulated, ErrorIsHonestOverSeeds) {
  test::expect_honest_over_seeds(
      [](int seed) { return tabulated_job(kPeak, "plain", seed, 1 << 16); }, peak_exact());
}

}  // namespace
}  // namespace strata
