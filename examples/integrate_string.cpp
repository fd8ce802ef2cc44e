// The library's API in a dozen lines: one integral from a TOML string on
// the first CPU device, its estimate printed with its standard error.
//   I = ∫_[0,1]^2 exp(-x² - y²) dx dy = (√π/2 erf(1))² = 0.5577462853510335
#include <cmath>
#include <cstdio>

#include "strata/engine.hpp"
#include "strata/error.hpp"

int main() {
  const char* config = R"toml(
[[job]]
name = "gauss-2d"
dims = 2
integrand = "exp(-x[0] * x[0] - x[1] * x[1])"
samples = 1e6
exact = 0.5577462853510335
)toml";
  try {
    strata::Session session;
    const std::vector<strata::Job> jobs = strata::jobs_from_toml(config, "example.toml");
    strata::Prepared job = session.prepare(jobs.at(0));
    const strata::Result r = session.run(job);
    const double z =
        std::abs(r.estimate.estimate - *r.job.integral().exact) / r.estimate.standard_error;
    std::printf("%s on %s: %.10g ± %.3g (%.2f standard errors from the exact %.10g)\n",
                r.job.name.c_str(), session.device_name().c_str(), r.estimate.estimate,
                r.estimate.standard_error, z, *r.job.integral().exact);
    for (const auto& w : r.warnings) std::printf("warning: %s\n", w.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
