// Every sampler on every domain with every importance method that applies
// there: the estimate within 4 sigma of the exact value, and the reported
// sigma honest over 32 seeds (the spread of the estimates and the mean z^2
// match it).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "test_support.hpp"

namespace strata {
namespace {

constexpr double kPi = std::numbers::pi;
// The integrands keep f / p bounded under every importance method here (an
// unbounded ratio has infinite variance, and no error bar is honest then),
// and depend on every coordinate, so that no sampler's error sinks to the
// rounding floor. Over the hemisphere, int z (z + 1/2 + x^2) dw
// = 2 pi / 3 + pi / 2 + pi / 4.
constexpr double kHemi = 2 * kPi / 3 + kPi / 2 + kPi / 4;

struct Case {
  const char* name;  // domain and importance
  const char* body;  // TOML lines: domain, dims, bounds, integrand, importance
  double exact;
};

const Case kCases[] = {
    {"box", "dims = 2\nupper = [2.0, 1.0]\nintegrand = \"x[0] * x[1] + 1\"\n", 3.0},
    {"box_inverse_cdf",
     "dims = 2\nupper = [2.0, 1.0]\nintegrand = \"x[0] * x[1] + 1\"\n"
     "importance = { method = \"inverse_cdf\", pdf = [\"(1 + t) / 4\", \"(1 + t) / 1.5\"], "
     "inverse_cdf = [\"sqrt(1 + 8 * u) - 1\", \"sqrt(1 + 3 * u) - 1\"] }\n",
     3.0},
    {"box_rejection",
     "dims = 2\nupper = [2.0, 1.0]\nintegrand = \"x[0] * x[1] + 1\"\n"
     "importance = { method = \"rejection\", pdf = \"(1 + x[0]) / 4\", max = 0.75 }\n",
     3.0},
    {"box_tabulated",
     "dims = 2\nupper = [2.0, 1.0]\nintegrand = \"x[0] * x[1] + 1\"\n"
     "importance = { method = \"tabulated\", bins = 16 }\n",
     3.0},
    {"hemisphere", "domain = \"hemisphere\"\nintegrand = \"x[2] * (x[2] + 0.5 + x[0] * x[0])\"\n",
     kHemi},
    {"hemisphere_cosine",
     "domain = \"hemisphere\"\nintegrand = \"x[2] * (x[2] + 0.5 + x[0] * x[0])\"\n"
     "importance = { method = \"cosine\" }\n",
     kHemi},
    {"hemisphere_rejection",
     "domain = \"hemisphere\"\nintegrand = \"x[2] * (x[2] + 0.5 + x[0] * x[0])\"\n"
     "importance = { method = \"rejection\", pdf = \"x[2] / M_PI\", max = 0.3183098861837907 }\n",
     kHemi},
    {"sphere", "domain = \"sphere\"\nintegrand = \"x[0] * x[0] + x[2] + x[1] * x[2]\"\n",
     4 * kPi / 3},
    {"sphere_rejection",
     "domain = \"sphere\"\nintegrand = \"x[0] * x[0] + x[2] + x[1] * x[2]\"\n"
     "importance = { method = \"rejection\", pdf = \"(2 + x[2]) / (8 * M_PI)\", "
     "max = 0.1193662073189215 }\n",
     4 * kPi / 3},
    {"simplex", "domain = \"simplex\"\ndims = 2\nintegrand = \"x[0] + x[0] * x[1] + 1\"\n",
     17.0 / 24},
    {"simplex_rejection",
     "domain = \"simplex\"\ndims = 2\nintegrand = \"x[0] + x[0] * x[1] + 1\"\n"
     "importance = { method = \"rejection\", pdf = \"1.5 * (1 + x[0])\", max = 3.0 }\n",
     17.0 / 24},
};

const char* kSamplers[] = {"plain", "stratified", "latin", "sobol", "vegas"};

Job job_for(const Case& c, const char* sampler, int seed, std::uint64_t samples) {
  std::ostringstream s;
  s << "[[job]]\nname = \"m\"\nsampler = \"" << sampler << "\"\nsamples = " << samples
    << "\nseed = " << seed << "\n"
    << c.body;
  // 64 batches, so that a replicated sampler's error rests on 63 degrees of
  // freedom and its z^2 averages close to 1 (with 16 it averages 15/13).
  if (std::string(sampler) != "vegas") s << "batch = " << samples / 64 << "\n";
  return test::job_from_toml(s.str());
}

bool applies(const Case& c, const char* sampler) {
  // vegas adapts its own density: it composes with the warps (cosine,
  // inverse_cdf) but not with rejection or tabulated.
  const std::string n = c.name;
  return std::string(sampler) != "vegas" ||
         (n.find("rejection") == std::string::npos && n.find("tabulated") == std::string::npos);
}

// The (case, sampler) pairs strata offers.
std::vector<std::tuple<int, int>> combinations() {
  std::vector<std::tuple<int, int>> out;
  for (int c = 0; c < static_cast<int>(std::size(kCases)); ++c)
    for (int s = 0; s < static_cast<int>(std::size(kSamplers)); ++s)
      if (applies(kCases[c], kSamplers[s])) out.emplace_back(c, s);
  return out;
}

class Matrix : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(Matrix, WithinFourSigmaAndHonest) {
  const Case& c = kCases[std::get<0>(GetParam())];
  const char* sampler = kSamplers[std::get<1>(GetParam())];
  const Estimate e = test::integrate(job_for(c, sampler, 1, 1 << 18));
  EXPECT_LT(std::abs(test::z_score(e, c.exact)), 4) << e.estimate << " vs " << c.exact;
  // 64 seeds: with 32, an honest sampler's mean z^2 leaves [0.5, 1.6] in
  // one case of 40, about once over this matrix; with 64, in one of 500.
  test::expect_honest_over_seeds([&](int seed) { return job_for(c, sampler, seed, 1 << 14); },
                                 c.exact, 64);
}

INSTANTIATE_TEST_SUITE_P(Combinations, Matrix, ::testing::ValuesIn(combinations()),
                         [](const auto& info) {
                           return std::string(kCases[std::get<0>(info.param)].name) + "_" +
                                  kSamplers[std::get<1>(info.param)];
                         });

}  // namespace
}  // namespace strata
