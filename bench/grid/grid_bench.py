#!/usr/bin/env python3
"""bench/grid/grid_bench.py -- a parameter grid against one job of all its
samples, and against one call per point of numpy and of the vegas package.

Usage: bench/grid/grid_bench.py [--build build] [--points 1000] [--samples 65536]
           [--repeats 3] [--sampler stratified] [--json OUT]
  (needs bench/.venv with numpy and vegas: python3 -m venv bench/.venv &&
   bench/.venv/bin/pip install numpy vegas)

The integrand: a 4-d Gaussian bump exp(-a |x - 1/2|^2) over [0, 1]^4, on a
grid of a = 1 .. 10 (POINTS values, evenly spaced). Timed, each as its own
process from start to exit, REPEATS times in turn (medians reported):
  grid      build/strata run: the grid job, SAMPLES per point (--sampler,
            strata's default: stratified)
  single    build/strata run: one job of POINTS x SAMPLES samples, the same
            sampler, at a = 5
  numpy     one numpy evaluation of SAMPLES uniform points per grid point,
            in a Python loop (the loop a user writes)
  py-vegas  vegas.Integrator per point: 5 iterations of SAMPLES/5, the
            last 5 of 10 averaged (the package's usual use), one call per point
Reported: grid / single (target <= 1.3), and the efficiency 1/(mean
sigma^2 x time) of the grid over numpy's and py-vegas's (target >= 50):
"to the same error" as a ratio of time at equal error.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.abspath(os.path.join(here, "..", ".."))

INTEGRAND = "real s = 0; for (int i = 0; i < 4; ++i) { real d = x[i] - 0.5; s += d * d; } return exp(-a * s);"


def values(points):
    return [1 + 9 * i / (points - 1) for i in range(points)]


def strata_config(path, name, samples, sampler, grid=None):
    with open(path, "w") as f:
        f.write('[[job]]\nname = "%s"\ndims = 4\nintegrand = "%s"\nsamples = %d\n'
                'sampler = "%s"\n' % (name, INTEGRAND, samples, sampler))
        if grid is None:
            f.write("params = { a = 5.0 }\n")
        else:
            f.write("[job.grid]\na = [%s]\n" % ", ".join(repr(v) for v in grid))


def timed(cmd, **kw):
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), p.stderr))
    return time.perf_counter() - t, p.stdout


NUMPY = r'''
import json, sys, time, numpy as np
a_values, n = json.loads(sys.argv[1]), int(sys.argv[2])
rng = np.random.default_rng(1)
out = []
for a in a_values:
    x = rng.random((n, 4))
    f = np.exp(-a * ((x - 0.5) ** 2).sum(axis=1))
    out.append((f.mean(), f.std(ddof=1) / np.sqrt(n)))
print(json.dumps(out))
'''

PY_VEGAS = r'''
import json, sys, numpy as np, vegas, gvar
a_values, n = json.loads(sys.argv[1]), int(sys.argv[2])
gvar.ranseed(1)
out = []
for a in a_values:
    @vegas.lbatchintegrand
    def f(x):
        return np.exp(-a * ((x - 0.5) ** 2).sum(axis=1))
    integ = vegas.Integrator([[0, 1]] * 4)
    integ(f, nitn=5, neval=n // 10)
    r = integ(f, nitn=5, neval=n // 10)
    out.append((r.mean, r.sdev))
print(json.dumps(out))
'''


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--build", default=os.path.join(root, "build"))
    p.add_argument("--points", type=int, default=1000)
    p.add_argument("--samples", type=int, default=1 << 16)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--sampler", default="stratified")
    p.add_argument("--json")
    a = p.parse_args()
    exe = os.path.join(a.build, "strata")
    py = os.path.join(root, "bench", ".venv", "bin", "python")
    grid = values(a.points)
    times = {k: [] for k in ("grid", "single", "numpy", "py-vegas")}
    sig2 = {}
    with tempfile.TemporaryDirectory(prefix="strata-grid-") as tmp:
        gcfg, scfg = os.path.join(tmp, "grid.toml"), os.path.join(tmp, "single.toml")
        strata_config(gcfg, "grid", a.samples, a.sampler, grid)
        strata_config(scfg, "single", a.samples * a.points, a.sampler)
        out = os.path.join(tmp, "out")
        # Untimed: builds (and caches) both programs.
        for cfg in (gcfg, scfg):
            timed([exe, "run", cfg, "-q", "--out", out])
        for _ in range(a.repeats):
            t, _ = timed([exe, "run", gcfg, "-q", "--out", out])
            times["grid"].append(t)
            t, _ = timed([exe, "run", scfg, "-q", "--out", out])
            times["single"].append(t)
            t, s = timed([py, "-c", NUMPY, json.dumps(grid), str(a.samples)])
            times["numpy"].append(t)
            sig2["numpy"] = statistics.mean(e[1] ** 2 for e in json.loads(s))
            t, s = timed([py, "-c", PY_VEGAS, json.dumps(grid), str(a.samples)])
            times["py-vegas"].append(t)
            sig2["py-vegas"] = statistics.mean(e[1] ** 2 for e in json.loads(s))
        with open(os.path.join(out, "grid.grid.json")) as f:
            pts = json.load(f)["points"]
        sig2["grid"] = statistics.mean(q["stderr"] ** 2 for q in pts)
    med = {k: statistics.median(v) for k, v in times.items()}
    eff = {k: 1 / (sig2[k] * med[k]) for k in sig2}
    report = {
        "points": a.points, "samples_per_point": a.samples, "repeats": a.repeats,
        "median_seconds": med, "mean_sigma2": sig2,
        "grid_over_single_time": med["grid"] / med["single"],
        "grid_over_numpy_efficiency": eff["grid"] / eff["numpy"],
        "grid_over_py_vegas_efficiency": eff["grid"] / eff["py-vegas"],
    }
    for k in ("grid", "single", "numpy", "py-vegas"):
        print("%-9s median %.3f s  (runs: %s)%s" % (
            k, med[k], ", ".join("%.3f" % t for t in times[k]),
            "  mean sigma^2 %.3g" % sig2[k] if k in sig2 else ""))
    print("grid / single time: %.2f (target <= 1.3)" % report["grid_over_single_time"])
    print("grid efficiency over numpy: %.1f, over py-vegas: %.1f (target >= 50)" % (
        report["grid_over_numpy_efficiency"], report["grid_over_py_vegas_efficiency"]))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(report, f, indent=2)


if __name__ == "__main__":
    main()
