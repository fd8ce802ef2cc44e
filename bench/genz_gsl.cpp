// bench/genz_gsl -- GSL's Monte Carlo integrators on the Genz batteries, the
// yardstick of bench/genz/battery.py.
//
// Usage: genz_gsl BATTERY METHOD CALLS SEED
//   BATTERY: one integrand a line (bench/genz/families.py writes them):
//              "name family d a_1..a_d u_1..u_d" for Genz's six families,
//              "name family d k (weight c_1..c_d w_1..w_d) x k" for a sum of
//              k Gaussian peaks (narrow_peak, bimodal)
//   METHOD:  plain | miser | vegas | vegas-onepass
//   CALLS:   function calls per integral
//   SEED:    the gsl_rng seed of this run (one process a seed, so that the
//            benchmark can time whole processes)
// Prints one tab-separated line per integrand: name method seed estimate
// sigma chi2_dof seconds calls (chi2_dof is 0 but for vegas; calls is how
// often the integrand was really called; seconds is the integrate calls'
// own wall time, without reading the battery or starting the process).
//
// vegas is the loop of GSL's own example: a warm-up call of CALLS/10 whose
// result is dropped, then one call of the other 9/10 that keeps the grid
// (stage 1) and averages its 5 iterations. vegas-onepass is a single call
// with all CALLS and default parameters (stage 0, 5 iterations), all of
// them averaged. GSL's vegas takes `calls` per iteration, so each call is
// given its share divided by the iterations. plain and miser take CALLS in
// one call with default parameters.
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

struct Peak {
  double norm = 0;             // weight / prod(w_i sqrt(2 pi))
  std::vector<double> c, k;    // centre, 1 / (w_i sqrt 2)
};

struct Genz {
  std::string name, family;
  int d = 0;
  std::vector<double> a, u;  // Genz's six families
  std::vector<Peak> peaks;   // narrow_peak, bimodal
  mutable std::size_t calls = 0;
};

// The six families (Genz, "A package for testing multiple integration
// subroutines", 1987), over [0, 1]^d, and sums of Gaussian peaks; one
// function each, picked once per integrand, so a call does no dispatch.
double oscillatory(double* x, std::size_t d, void* p) {
  const Genz& g = *static_cast<const Genz*>(p);
  ++g.calls;
  double s = 0;
  for (std::size_t i = 0; i < d; ++i) s += g.a[i] * x[i];
  return std::cos(2 * M_PI * g.u[0] + s);
}

double product_peak(double* x, std::size_t d, void* p) {
  const Genz& g = *static_cast<const Genz*>(p);
  ++g.calls;
  double prod = 1;
  for (std::size_t i = 0; i < d; ++i) {
    const double t = x[i] - g.u[i];
    prod *= 1 / (1 / (g.a[i] * g.a[i]) + t * t);
  }
  return prod;
}

double corner_peak(double* x, std::size_t d, void* p) {
  const Genz& g = *static_cast<const Genz*>(p);
  ++g.calls;
  double s = 0;
  for (std::size_t i = 0; i < d; ++i) s += g.a[i] * x[i];
  return std::pow(1 + s, -static_cast<double>(d + 1));
}

double gaussian(double* x, std::size_t d, void* p) {
  const Genz& g = *static_cast<const Genz*>(p);
  ++g.calls;
  double s = 0;
  for (std::size_t i = 0; i < d; ++i) {
    const double t = g.a[i] * (x[i] - g.u[i]);
    s += t * t;
  }
  return std::exp(-s);
}

double continuous(double* x, std::size_t d, void* p) {
  const Genz& g = *static_cast<const Genz*>(p);
  ++g.calls;
  double s = 0;
  for (std::size_t i = 0; i < d; ++i) s += g.a[i] * std::fabs(x[i] - g.u[i]);
  return std::exp(-s);
}

// zero unless x0 <= u0 and x1 <= u1
double discontinuous(double* x, std::size_t d, void* p) {
  const Genz& g = *static_cast<const Genz*>(p);
  ++g.calls;
  if (x[0] > g.u[0] || x[1] > g.u[1]) return 0;
  double s = 0;
  for (std::size_t i = 0; i < d; ++i) s += g.a[i] * x[i];
  return std::exp(s);
}

double peaks(double* x, std::size_t d, void* p) {
  const Genz& g = *static_cast<const Genz*>(p);
  ++g.calls;
  double r = 0;
  for (const Peak& pk : g.peaks) {
    double s = 0;
    for (std::size_t i = 0; i < d; ++i) {
      const double t = (x[i] - pk.c[i]) * pk.k[i];
      s += t * t;
    }
    r += pk.norm * std::exp(-s);
  }
  return r;
}

using Fn = double (*)(double*, std::size_t, void*);

Fn function_of(const std::string& family) {
  if (family == "oscillatory") return &oscillatory;
  if (family == "product_peak") return &product_peak;
  if (family == "corner_peak") return &corner_peak;
  if (family == "gaussian") return &gaussian;
  if (family == "continuous") return &continuous;
  if (family == "discontinuous") return &discontinuous;
  if (family == "narrow_peak" || family == "bimodal") return &peaks;
  return nullptr;
}

[[noreturn]] void fail(const char* path, int line, const std::string& why) {
  std::fprintf(stderr, "genz_gsl: %s:%d: %s\n", path, line, why.c_str());
  std::exit(2);
}

std::vector<Genz> read_battery(const char* path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "genz_gsl: cannot read %s\n", path);
    std::exit(2);
  }
  std::vector<Genz> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::istringstream s(line);
    Genz g;
    if (!(s >> g.name >> g.family >> g.d)) continue;
    if (!function_of(g.family)) fail(path, n, "unknown family " + g.family);
    if (g.d < 2) fail(path, n, "dimension below 2");
    if (function_of(g.family) == &peaks) {
      int k = 0;
      if (!(s >> k) || k < 1) fail(path, n, "a peak count of at least 1 expected after d");
      for (int j = 0; j < k; ++j) {
        Peak pk;
        double weight = 0, w = 0;
        s >> weight;
        pk.norm = weight;
        pk.c.resize(g.d);
        pk.k.resize(g.d);
        for (auto& v : pk.c) s >> v;
        for (auto& v : pk.k) {
          s >> w;
          v = 1 / (w * std::sqrt(2.0));
          pk.norm /= w * std::sqrt(2 * M_PI);
        }
        g.peaks.push_back(pk);
      }
    } else {
      g.a.resize(g.d);
      g.u.resize(g.d);
      for (auto& v : g.a) s >> v;
      for (auto& v : g.u) s >> v;
    }
    if (!s) fail(path, n, "fewer numbers than the family needs");
    out.push_back(g);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr,
                 "usage: genz_gsl BATTERY plain|miser|vegas|vegas-onepass CALLS SEED\n");
    return 2;
  }
  const std::vector<Genz> battery = read_battery(argv[1]);
  const std::string method = argv[2];
  const std::size_t calls = std::strtoull(argv[3], nullptr, 10);
  const unsigned long seed = std::strtoul(argv[4], nullptr, 10);
  if (method != "plain" && method != "miser" && method != "vegas" && method != "vegas-onepass") {
    std::fprintf(stderr, "genz_gsl: unknown method %s (plain, miser, vegas, vegas-onepass)\n",
                 method.c_str());
    return 2;
  }
  gsl_rng_env_setup();
  for (const Genz& g : battery) {
    std::vector<double> lo(g.d, 0.0), hi(g.d, 1.0);
    gsl_monte_function F = {function_of(g.family), static_cast<std::size_t>(g.d),
                            const_cast<Genz*>(&g)};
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
    } else {  // vegas-onepass
      gsl_monte_vegas_state* s = gsl_monte_vegas_alloc(g.d);
      gsl_monte_vegas_params p;
      gsl_monte_vegas_params_get(s, &p);
      gsl_monte_vegas_integrate(&F, lo.data(), hi.data(), g.d, calls / p.iterations, r, s, &res,
                                &err);
      chi2 = gsl_monte_vegas_chisq(s);
      gsl_monte_vegas_free(s);
    }
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s\t%s\t%lu\t%.17g\t%.17g\t%.6g\t%.6g\t%zu\n", g.name.c_str(), method.c_str(),
                seed, res, err, chi2, t, g.calls);
    std::fflush(stdout);
    gsl_rng_free(r);
  }
  return 0;
}
