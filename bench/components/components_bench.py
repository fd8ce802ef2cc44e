#!/usr/bin/env python3
"""bench/components/components_bench.py -- one job of K components against K
scalar jobs of the same points, and against numpy and the vegas package
integrating the same K-vector.

Usage: bench/components/components_bench.py [--build build] [--components 8]
           [--samples 4194304] [--repeats 3] [--sampler stratified] [--json OUT]
  (needs bench/.venv with numpy and vegas: python3 -m venv bench/.venv &&
   bench/.venv/bin/pip install numpy vegas)

The integrands: K Gaussian bumps exp(-a_k |x - 1/2|^2) over [0, 1]^4, a_k
= 1 .. 10 evenly spaced. Timed, each as its own process from start to
exit, REPEATS times in turn (medians reported):
  vector    build/strata run: one job, components = K, SAMPLES samples in
            256 batches (so that its errors rest on 255 degrees of freedom)
  scalar    build/strata run: one config of K such jobs of SAMPLES samples, one
            per a_k (they share one program: only a parameter differs)
  numpy     one numpy evaluation of the K-vector at SAMPLES uniform points
            (in chunks of 2^20)
  py-vegas  vegas.Integrator on the array-valued integrand: 10 iterations
            of SAMPLES/20, the last 5 averaged
Reported: vector / scalar time, and the efficiency 1/(mean sigma^2 x time)
of the vector job over each of the others.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.abspath(os.path.join(here, "..", ".."))

BUMP = "exp(-%r * ((x[0]-0.5)*(x[0]-0.5) + (x[1]-0.5)*(x[1]-0.5) + (x[2]-0.5)*(x[2]-0.5) + (x[3]-0.5)*(x[3]-0.5)))"


def values(k):
    return [1 + 9 * i / (k - 1) for i in range(k)]


def vector_config(path, samples, sampler, a):
    with open(path, "w") as f:
        f.write('[[job]]\nname = "vector"\ndims = 4\nsamples = %d\nbatch = %d\nsampler = "%s"\n'
                'integrand = [%s]\n' % (samples, samples // 256, sampler,
                                       ", ".join('"%s"' % (BUMP % v) for v in a)))


def scalar_config(path, samples, sampler, a):
    with open(path, "w") as f:
        for i, v in enumerate(a):
            f.write('[[job]]\nname = "s%d"\ndims = 4\nsamples = %d\nbatch = %d\nsampler = "%s"\n'
                    'integrand = "%s"\nparams = { a = %r }\n'
                    % (i, samples, samples // 256, sampler, (BUMP % 1.0).replace("1.0", "a", 1), v))


def timed(cmd):
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), p.stderr))
    return time.perf_counter() - t, p.stdout


NUMPY = r'''
import json, sys, numpy as np
a, n = np.array(json.loads(sys.argv[1])), int(sys.argv[2])
rng = np.random.default_rng(1)
s1 = np.zeros(len(a)); s2 = np.zeros(len(a)); left = n
while left:
    m = min(left, 1 << 20); left -= m
    r2 = ((rng.random((m, 4)) - 0.5) ** 2).sum(axis=1)
    f = np.exp(-np.outer(r2, a))
    s1 += f.sum(axis=0); s2 += (f * f).sum(axis=0)
mean = s1 / n
print(json.dumps(list(np.sqrt((s2 / n - mean ** 2) / (n - 1)))))
'''

PY_VEGAS = r'''
import json, sys, numpy as np, vegas, gvar
a, n = np.array(json.loads(sys.argv[1])), int(sys.argv[2])
gvar.ranseed(1)
@vegas.lbatchintegrand
def f(x):
    return np.exp(-np.outer(((x - 0.5) ** 2).sum(axis=1), a))
integ = vegas.Integrator([[0, 1]] * 4)
integ(f, nitn=5, neval=n // 20)
r = integ(f, nitn=5, neval=n // 20)
print(json.dumps([float(v.sdev) for v in r]))
'''


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--build", default=os.path.join(root, "build"))
    p.add_argument("--components", type=int, default=8)
    p.add_argument("--samples", type=int, default=1 << 22)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--sampler", default="stratified")
    p.add_argument("--json")
    o = p.parse_args()
    exe = os.path.join(o.build, "strata")
    py = os.path.join(root, "bench", ".venv", "bin", "python")
    a = values(o.components)
    times = {k: [] for k in ("vector", "scalar", "numpy", "py-vegas")}
    sig2 = {}
    with tempfile.TemporaryDirectory(prefix="strata-components-") as tmp:
        vcfg, scfg = os.path.join(tmp, "vector.toml"), os.path.join(tmp, "scalar.toml")
        vector_config(vcfg, o.samples, o.sampler, a)
        scalar_config(scfg, o.samples, o.sampler, a)
        out = os.path.join(tmp, "out")
        for cfg in (vcfg, scfg):  # untimed: builds and caches the programs
            timed([exe, "run", cfg, "-q", "--out", out])
        for _ in range(o.repeats):
            t, _ = timed([exe, "run", vcfg, "-q", "--out", out])
            times["vector"].append(t)
            t, _ = timed([exe, "run", scfg, "-q", "--out", out])
            times["scalar"].append(t)
            t, s = timed([py, "-c", NUMPY, json.dumps(a), str(o.samples)])
            times["numpy"].append(t)
            sig2["numpy"] = statistics.mean(e ** 2 for e in json.loads(s))
            t, s = timed([py, "-c", PY_VEGAS, json.dumps(a), str(o.samples)])
            times["py-vegas"].append(t)
            sig2["py-vegas"] = statistics.mean(e ** 2 for e in json.loads(s))
        with open(os.path.join(out, "vector.json")) as f:
            sig2["vector"] = statistics.mean(e ** 2 for e in json.load(f)["stderr"])
        scal = []
        for i in range(o.components):
            with open(os.path.join(out, "s%d.json" % i)) as f:
                scal.append(json.load(f)["stderr"] ** 2)
        sig2["scalar"] = statistics.mean(scal)
    med = {k: statistics.median(v) for k, v in times.items()}
    eff = {k: 1 / (sig2[k] * med[k]) for k in sig2}
    report = {"components": o.components, "samples": o.samples, "sampler": o.sampler,
              "repeats": o.repeats, "median_seconds": med, "mean_sigma2": sig2,
              "vector_over_scalar_time": med["vector"] / med["scalar"],
              "efficiency_over": {k: eff["vector"] / eff[k] for k in ("scalar", "numpy", "py-vegas")}}
    for k in times:
        print("%-9s median %.3f s  (runs: %s)  mean sigma^2 %.3g" % (
            k, med[k], ", ".join("%.3f" % t for t in times[k]), sig2[k]))
    print("vector / scalar time: %.2f" % report["vector_over_scalar_time"])
    print("vector efficiency over " + ", ".join(
        "%s %.3g" % kv for kv in report["efficiency_over"].items()))
    if o.json:
        with open(o.json, "w") as f:
            json.dump(report, f, indent=2)


if __name__ == "__main__":
    main()
