// bench/genz_gsl -- GSL's Monte Carlo integrators on the Genz battery, the
// yardstick of bench/genz/battery.py.
//
// Usage: genz_gsl BATTERY METHOD CALLS SEEDS
//   BATTERY: lines "name family d a_1..a_d u_1..u_d" (battery.py writes it)
//   METHOD:  plain | miser | vegas
//   CALLS:   function calls per integral
//   SEEDS:   runs per integrand, with gsl_rng seeds 1 .. SEEDS
// Prints one tab-separated line per run: name method seed estimate sigma
// chi2_dof seconds calls (chi2_dof is 0 but for vegas; calls is what the
// integrand was really called).
//
// vegas follows GSL's own example: a warm-up call of CALLS/10 whose result
// is dropped, then one call of the other 9/10 that keeps the grid (stage 1)
// and averages its 5 iterations. GSL's vegas takes `calls` per iteration, so
// each call is given its share divided by the 5 iterations. plain and miser
// take CALLS in one call with default parameters. Times are of the integrate
// calls alone.
#include <gsl/gsl_monte_miser.h>
#include <gsl/gsl_monte_plain.h>
#include <gsl/gsl_monte_vegas.h>
#include <gsl/gsl_rng.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Genz {
  std::string name, family;
  int d = 0;
  std::vector<double> a, u;
  mutable std::size_t calls = 0;
};

// The six families (Genz, "A package for testing multiple integration
// subroutines", 1987), over [0, 1]^d.
double genz(double* x, std::size_t d, void* p) {
  const Genz& g = *static_cast<const Genz*>(p);
  ++g.calls;
  const std::string& f = g.family;
  double s = 0;
  if (f == "oscillatory") {
    for (std::size_t i = 0; i < d; ++i) s += g.a[i] * x[i];
    return std::cos(2 * M_PI * g.u[0] + s);
  }
  if (f == "product_peak") {
    double prod = 1;
    for (std::size_t i = 0; i < d; ++i) {
      const double t = x[i] - g.u[i];
      prod *= 1 / (1 / (g.a[i] * g.a[i]) + t * t);
    }
    return prod;
  }
  if (f == "corner_peak") {
    for (std::size_t i = 0; i < d; ++i) s += g.a[i] * x[i];
    return std::pow(1 + s, -static_cast<double>(d + 1));
  }
  if (f == "gaussian") {
    for (std::size_t i = 0; i < d; ++i) {
      const double t = g.a[i] * (x[i] - g.u[i]);
      s += t * t;
    }
    return std::exp(-s);
  }
  if (f == "continuous") {
    for (std::size_t i = 0; i < d; ++i) s += g.a[i] * std::fabs(x[i] - g.u[i]);
    return std::exp(-s);
  }
  // discontinuous
  if (x[0] > g.u[0] || x[1] > g.u[1]) return 0;
  for (std::size_t i = 0; i < d; ++i) s += g.a[i] * x[i];
  return std::exp(s);
}

std::vector<Genz> read_battery(const char* path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "genz_gsl: cannot read %s\n", path);
    std::exit(2);
  }
  std::vector<Genz> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    Genz g;
    if (!(s >> g.name >> g.family >> g.d)) continue;
    g.a.resize(g.d);
    g.u.resize(g.d);
    for (auto& v : g.a) s >> v;
    for (auto& v : g.u) s >> v;
    out.push_back(g);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: genz_gsl BATTERY plain|miser|vegas CALLS SEEDS\n");
    return 2;
  }
  const std::vector<Genz> battery = read_battery(argv[1]);
  const std::string method = argv[2];
  const std::size_t calls = std::strtoull(argv[3], nullptr, 10);
  const int seeds = std::atoi(argv[4]);
  gsl_rng_env_setup();
  for (const Genz& g : battery) {
    std::vector<double> lo(g.d, 0.0), hi(g.d, 1.0);
    gsl_monte_function F = {&genz, static_cast<std::size_t>(g.d), const_cast<Genz*>(&g)};
    for (int seed = 1; seed <= seeds; ++seed) {
      g.calls = 0;
      gsl_rng* r = gsl_rng_alloc(gsl_rng_default);
      gsl_rng_set(r, seed);
      double res = 0, err = 0, chi2 = 0;
      const auto t0 = std::chrono::steady_clock::now();
      if (method == "plain") {
        gsl_monte_plain_state* s = gsl_monte_plain_alloc(g.d);
        gsl_monte_plain_integrate(&F, lo.data(), hi.data(), g.d, calls, r, s, &res, &err);
        gsl_monte_plain_free(s);
      } else if (method == "miser") {
        gsl_monte_miser_state* s = gsl_monte_miser_alloc(g.d);
        gsl_monte_miser_integrate(&F, lo.data(), hi.data(), g.d, calls, r, s, &res, &err);
        gsl_monte_miser_free(s);
      } else if (method == "vegas") {
        gsl_monte_vegas_state* s = gsl_monte_vegas_alloc(g.d);
        gsl_monte_vegas_params p;
        gsl_monte_vegas_params_get(s, &p);
        const std::size_t its = p.iterations;
        gsl_monte_vegas_integrate(&F, lo.data(), hi.data(), g.d, calls / 10 / its, r, s, &res,
                                  &err);
        gsl_monte_vegas_params_get(s, &p);
        p.stage = 1;
        gsl_monte_vegas_params_set(s, &p);
        gsl_monte_vegas_integrate(&F, lo.data(), hi.data(), g.d, (calls - calls / 10) / its, r, s,
                                  &res, &err);
        chi2 = gsl_monte_vegas_chisq(s);
        gsl_monte_vegas_free(s);
      } else {
        std::fprintf(stderr, "genz_gsl: unknown method %s\n", method.c_str());
        return 2;
      }
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%s\t%s\t%d\t%.17g\t%.17g\t%.6g\t%.6g\t%zu\n", g.name.c_str(), method.c_str(),
                  seed, res, err, chi2, t, g.calls);
      std::fflush(stdout);
      gsl_rng_free(r);
    }
  }
  return 0;
}
