// Sobol' points on the device: it draws the host's points, and beats plain
// Monte Carlo tenfold on a smooth integrand.
#include "rng/sobol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sobol_points.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::sobol_scrambled_point;

// The device draws the host's points: the estimate of a linear integrand is
// the mean over the host's scrambled points.
TEST(Sobol, DeviceDrawsTheHostsPoints) {
  Job job = test::job_from_toml(R"toml([[job]]
name = "sobol-host"
dims = 3
integrand = "x[0] + 2 * x[1] + 4 * x[2] * x[2]"
samples = 3072
batch = 1024
sampler = "sobol"
seed = 11
)toml");
  const Estimate e = test::integrate(job);
  double sum = 0;
  for (std::uint64_t b = 0; b < 3; ++b) {
    std::vector<std::uint32_t> w;
    sobol_scramble(job.seed, job.stream(), b, 3, 10, &w);
    for (std::uint32_t j = 0; j < 1024; ++j) {
      double x[3];
      for (int d = 0; d < 3; ++d)
        x[d] = (sobol_scrambled_point(&w[static_cast<std::size_t>(d * 11)], 10, j) + 0.5) * 0x1p-32;
      sum += x[0] + 2 * x[1] + 4 * x[2] * x[2];
    }
  }
  EXPECT_NEAR(e.estimate, sum / 3072, 1e-13);
}

// The gain the sampler exists for: at 2^22 samples on a smooth 2-d integrand,
// a standard error at least 10 times below plain Monte Carlo's.
TEST(Sobol, TenTimesBelowPlainOnASmooth2dIntegrand) {
  auto job = [](const char* sampler) {
    return test::job_from_toml(std::string(R"toml([[job]]
name = "smooth2"
dims = 2
integrand = "exp(x[0] + x[1])"
samples = 4194304
sampler = ")toml") + sampler + "\"\n");
  };
  const Estimate plain = test::integrate(job("plain"));
  const Estimate sobol = test::integrate(job("sobol"));
  const double exact = std::pow(std::exp(1.0) - 1, 2);
  EXPECT_LT(std::abs(sobol.estimate - exact), 4 * sobol.standard_error + 1e-14);
  EXPECT_GT(plain.standard_error / sobol.standard_error, 10.0)
      << plain.standard_error << " " << sobol.standard_error;
}

}  // namespace
}  // namespace strata
