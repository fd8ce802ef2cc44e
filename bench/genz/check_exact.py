#!/usr/bin/env python3
"""bench/genz/check_exact.py -- checks the batteries' exact values and the
three writings of each integrand against one another, once, by hand (not
in CI: it takes minutes and needs scipy and GSL).

Usage: bench/genz/check_exact.py --battery 11,12,13 [--build build]
           [--samples 16777216]
  (run it with bench/.venv/bin/python after bench/genz/run.sh made it, and
   pip install scipy there)

Per integrand of families.py:
  quad     the closed form against a product of 1-d scipy quadratures, for
           the families that factor over the axes (all but corner_peak;
           oscillatory through the complex factors of exp(i a.x)); its
           relative difference
  numpy    numpy_f (what the vegas package integrates) by scrambled Sobol'
           points (16 replicates of 2^16), or, for the Gaussian sums, by
           2^20 samples of the untruncated peaks (f/p inside the cube, with
           p their mixture density from scipy.stats; its sigma at least
           1/2^20, what so many samples resolve of the mass outside); its z
           against the closed form
  sobol,   the OpenCL body through build/strata run, SAMPLES samples; z
  vegas
  gsl      the C function through build/bench/genz_gsl vegas, 2^22 calls; z
A value is called bad when quad differs by more than 1e-9 relative, or when
every z is beyond 5 (a peak that some method misses leaves the others).
Exits 1 if any value is bad.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
import families  # noqa: E402
import numpy as np  # noqa: E402
from scipy import integrate, stats  # noqa: E402


def quad_value(g):
    fam, d = g["family"], g["d"]
    if fam == "corner_peak":
        return None
    q = lambda f, lo=0.0, hi=1.0, **kw: integrate.quad(f, lo, hi, epsabs=0, epsrel=1e-13,
                                                       limit=200, **kw)[0]
    if fam in families.PEAK_FAMILIES:
        return sum(pk["weight"] * math.prod(
            q(lambda t, c=c, w=w: math.exp(-((t - c) / w) ** 2 / 2) / (w * math.sqrt(2 * math.pi)),
              points=[c])
            for c, w in zip(pk["centre"], pk["width"])) for pk in g["peaks"])
    a, u = g["a"], g["u"]
    if fam == "oscillatory":
        p = complex(math.cos(2 * math.pi * u[0]), math.sin(2 * math.pi * u[0]))
        for ai in a:
            p *= complex(q(lambda t: math.cos(ai * t)), q(lambda t: math.sin(ai * t)))
        return p.real
    f1 = {"product_peak": lambda ai, ui: q(lambda t: 1 / (ai ** -2 + (t - ui) ** 2)),
          "gaussian": lambda ai, ui: q(lambda t: math.exp(-(ai * (t - ui)) ** 2)),
          "continuous": lambda ai, ui: q(lambda t: math.exp(-ai * abs(t - ui)), points=[ui])}
    if fam in f1:
        return math.prod(f1[fam](ai, ui) for ai, ui in zip(a, u))
    return math.prod(q(lambda t: math.exp(ai * t), 0.0, u[i] if i < 2 else 1.0)
                     for i, ai in enumerate(a))


def numpy_estimate(g, rng_seed=1):
    f = families.numpy_f(g)
    d = g["d"]
    if g["family"] in families.PEAK_FAMILIES:
        rng = np.random.default_rng(rng_seed)
        n = 1 << 20
        ws = np.array([pk["weight"] for pk in g["peaks"]])
        pick = rng.choice(len(ws), size=n, p=ws / ws.sum())
        x = np.empty((n, d))
        for k, pk in enumerate(g["peaks"]):
            sel = pick == k
            x[sel] = rng.normal(pk["centre"], pk["width"], size=(sel.sum(), d))
        dens = sum(pk["weight"] * np.prod(stats.norm.pdf(x, pk["centre"], pk["width"]), axis=1)
                   for pk in g["peaks"]) / ws.sum()
        inside = np.all((x >= 0) & (x <= 1), axis=1)
        v = np.where(inside, f(np.clip(x, 0, 1)) / dens, 0.0)
        # f/p is 1 inside, so with no sample outside the spread is rounding
        # alone: n samples resolve the mass outside to about 1/n
        return v.mean(), max(v.std(ddof=1) / math.sqrt(n), 1 / n)
    reps = [f(stats.qmc.Sobol(d, scramble=True, seed=rng_seed * 1000 + r).random_base2(16)).mean()
            for r in range(16)]
    return float(np.mean(reps)), float(np.std(reps, ddof=1) / math.sqrt(len(reps)))


def z(est, sig, exact):
    return (est - exact) / sig if sig > 0 else (0.0 if est == exact else math.inf)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--battery", required=True)
    p.add_argument("--build", default=os.path.join(here, "..", "..", "build"))
    p.add_argument("--samples", type=int, default=1 << 24)
    a = p.parse_args()
    bad = 0
    print(f"{'battery':>9} {'integrand':17}{'exact':>14}{'quad rel':>10}{'numpy z':>9}"
          f"{'sobol z':>9}{'vegas z':>9}{'gsl z':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for label in a.battery.split(","):
            gs = families.battery(label)
            cfg, gfile = os.path.join(tmp, f"{label}.toml"), os.path.join(tmp, f"{label}.gsl")
            with open(cfg, "w") as f:
                f.write("".join(families.strata_job(g, a.samples) for g in gs))
            with open(gfile, "w") as f:
                f.write("".join(families.gsl_line(g) for g in gs))
            st = {}
            for s in ("sobol", "vegas"):
                out = os.path.join(tmp, f"{label}-{s}")
                subprocess.run([os.path.join(a.build, "strata"), "run", cfg, "--sampler", s,
                                "--quiet", "--out", out], check=True)
                for g in gs:
                    r = json.load(open(os.path.join(out, g["name"] + ".json")))
                    st[(s, g["name"])] = (r["estimate"], r["stderr"])
            gl = subprocess.run([os.path.join(a.build, "bench", "genz_gsl"), gfile, "vegas",
                                 str(1 << 22), "1"], check=True, capture_output=True,
                                text=True).stdout
            gsl = {ln.split("\t")[0]: (float(ln.split("\t")[3]), float(ln.split("\t")[4]))
                   for ln in gl.splitlines()}
            for g in gs:
                ex = families.exact(g)
                qv = quad_value(g)
                qrel = abs(qv - ex) / abs(ex) if qv is not None else None
                zs = [z(*numpy_estimate(g), ex), z(*st[("sobol", g["name"])], ex),
                      z(*st[("vegas", g["name"])], ex), z(*gsl[g["name"]], ex)]
                is_bad = (qrel is not None and qrel > 1e-9) or all(abs(v) > 5 for v in zs)
                bad += is_bad
                print(f"{label:>9} {g['name']:17}{ex:>14.8g}"
                      f"{('-' if qrel is None else f'{qrel:.1e}'):>10}"
                      + "".join(f"{v:>9.2f}" for v in zs) + ("  BAD" if is_bad else ""))
    print(f"\n{bad} bad values")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
