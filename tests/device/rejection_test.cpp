// Rejection importance sampling: candidates uniform on the domain, kept
// with probability pdf / max. Analytic integrals within 4 sigma on a box and
// on the hemisphere, zero variance when pdf has the integrand's shape,
// honest errors over seeds, and the acceptance (checked against
// 1 / (max * measure)).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "strata/config.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::job_from_toml;
using test::z_score;

Job rejection_job(const std::string& body, const char* sampler, int seed,
                  std::uint64_t samples = 1 << 18) {
  std::ostringstream s;
  s << "[[job]]\nname = \"r\"\nsampler = \"" << sampler << "\"\nsamples = " << samples
    << "\nseed = " << seed << "\n"
    << body;
  return job_from_toml(s.str());
}

// int_0^1 x^2 dx with p = 2x: f / p = x / 2.
const char* kRamp =
    "dims = 1\nintegrand = \"x[0] * x[0]\"\n"
    "importance = { method = \"rejection\", pdf = \"2 * x[0]\", max = 2.0 }\n";

TEST(Rejection, WithinFourSigmaForEveryPointSet) {
  for (const char* sampler : {"plain", "stratified", "latin", "sobol"}) {
    const Estimate e = test::integrate(rejection_job(kRamp, sampler, 1));
    EXPECT_LT(std::abs(z_score(e, 1.0 / 3)), 4) << sampler << ": " << e.estimate;
    // Half the candidates are kept: 1 / (max * length).
    const double kept = static_cast<double>(e.used) / e.attempts;
    EXPECT_NEAR(kept, 0.5, 5 * std::sqrt(0.25 / e.attempts)) << sampler;
  }
}

TEST(Rejection, ZeroVarianceWhenThePdfHasTheIntegrandsShape) {
  // 8 x y over the unit square with p = 4 x y: every sample is 2.
  const Estimate e = test::integrate(rejection_job(
      "dims = 2\nintegrand = \"8 * x[0] * x[1]\"\n"
      "importance = { method = \"rejection\", pdf = \"4 * x[0] * x[1]\", max = 4.0 }\n",
      "plain", 1, 1 << 16));
  EXPECT_NEAR(e.estimate, 2.0, 1e-12);
  EXPECT_LT(e.standard_error, 1e-12);
}

TEST(Rejection, WorksOnTheHemisphere) {
  // int z^2 dw = 2 pi / 3, with p = z / pi (the cosine lobe, bounded by 1 / pi).
  const Estimate e = test::integrate(rejection_job(
      "domain = \"hemisphere\"\nintegrand = \"x[2] * x[2]\"\n"
      "importance = { method = \"rejection\", pdf = \"x[2] / M_PI\", max = 0.3183098861837907 }\n",
      "plain", 2));
  EXPECT_LT(std::abs(z_score(e, 2 * std::numbers::pi / 3)), 4) << e.estimate;
}

TEST(Rejection, ErrorIsHonestOverSeeds) {
  test::expect_honest_over_seeds(
      [](int seed) { return rejection_job(kRamp, "plain", seed, 1 << 16); }, 1.0 / 3);
}

}  // namespace
}  // namespace strata
