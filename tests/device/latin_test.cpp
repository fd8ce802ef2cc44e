// Latin hypercube batches: every axis of every batch has one sample in each
// of its n slices, which removes the error of additive integrands.
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace strata {
namespace {

// floor(n x_d) takes each of 0 .. n-1 exactly once per batch when the batch
// is a Latin hypercube, so every batch mean is (n - 1) / 2 and the batch
// means do not spread at all; a collision anywhere would show.
TEST(Latin, EverySliceHoldsOneSample) {
  for (int axis : {0, 4}) {
    for (const char* batch : {"1000", "4096", "777"}) {
      Job job =
          test::job_from_toml(std::string("[[job]]\nname = \"slices\"\ndims = 5\n") +
                              "integrand = \"floor(x[" + std::to_string(axis) + "] * " + batch +
                              ".0)\"\nsamples = " + std::to_string(5 * std::stoi(batch)) +
                              "\nbatch = " + batch + "\nsampler = \"latin\"\n");
      const Estimate e = test::integrate(job);
      const double n = std::stod(batch);
      EXPECT_NEAR(e.estimate, (n - 1) / 2, 1e-12 * n) << "axis " << axis << " batch " << batch;
      EXPECT_LT(e.standard_error, 1e-9);
    }
  }
}

// On an additive integrand the only error left is that of the sum of
// one-dimensional stratified estimates: orders of magnitude below plain.
TEST(Latin, RemovesMostOfTheErrorOfAnAdditiveIntegrand) {
  auto job = [](const char* sampler) {
    return test::job_from_toml(std::string(R"toml([[job]]
name = "additive"
dims = 6
integrand = "exp(x[0]) + sin(x[1]) + x[2] * x[2] + sqrt(x[3]) + x[4] + cos(x[5])"
samples = 1048576
batch = 65536
sampler = ")toml") + sampler + "\"\n");
  };
  const Estimate plain = test::integrate(job("plain"));
  const Estimate latin = test::integrate(job("latin"));
  const double exact =
      (std::exp(1.0) - 1) + (1 - std::cos(1.0)) + 1.0 / 3 + 2.0 / 3 + 0.5 + std::sin(1.0);
  EXPECT_LT(std::abs(latin.estimate - exact), 4 * latin.standard_error);
  EXPECT_GT(plain.standard_error / latin.standard_error, 100.0) << plain.standard_error << " " << latin.standard_error;
}

}  // namespace
}  // namespace strata
