#!/usr/bin/env python3
"""bench/genz/py_vegas_run.py -- one run of the vegas package (G. P. Lepage's
VEGAS+) on one integrand, as its own process, so that bench/genz/battery.py
can time the whole of it: interpreter start-up, imports, integration.

Usage: py_vegas_run.py INTEGRAND.json CALLS SEED
  INTEGRAND.json: one integrand of bench/genz/families.py
Prints one JSON object: estimate, sigma, chi2_dof, q, seconds (the two
integrator calls alone), calls (the integrand's points, counted).

The run: a batch integrand over numpy arrays; 10 iterations of CALLS/20
evaluations each that only adapt (their result is dropped), then 10 more
of CALLS/20 whose weighted average is the result. gvar.ranseed(SEED) seeds
the package's generator (vegas 6 draws from gvar.RNG, not numpy.random),
so a run is repeatable.
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import families  # noqa: E402
import gvar  # noqa: E402
import vegas  # noqa: E402


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: py_vegas_run.py INTEGRAND.json CALLS SEED")
    g = json.load(open(sys.argv[1]))
    calls, seed = int(sys.argv[2]), int(sys.argv[3])
    f = families.numpy_f(g)
    n = [0]

    def counted(x):
        n[0] += x.shape[0]
        return f(x)

    gvar.ranseed(seed)
    t0 = time.perf_counter()
    integ = vegas.Integrator([[0, 1]] * g["d"])
    F = vegas.lbatchintegrand(counted)
    integ(F, nitn=10, neval=calls // 20)
    r = integ(F, nitn=10, neval=calls // 20)
    t = time.perf_counter() - t0
    print(json.dumps({"estimate": r.mean, "sigma": r.sdev,
                      "chi2_dof": r.chi2 / r.dof if r.dof else 0.0, "q": r.Q, "seconds": t,
                      "calls": n[0]}))


if __name__ == "__main__":
    main()
