#!/usr/bin/env python3
"""bench/sampler_gains.py -- each point set against plain Monte Carlo.

Usage: bench/sampler_gains.py [--strata build/strata] [--samples 4194304] [CONFIG...]
(default config: bench/gains/smooth2d.toml)

Runs every job of the configs once per sampler (--sampler replaces the
configs' own) with the same sample count and seed, and prints per job and
sampler: stderr; the gain at equal samples, stderr_plain / stderr; the gain at
equal time, efficiency / efficiency_plain with efficiency = 1/(stderr^2 t);
and |error| / stderr. Each run is made twice and the second, with a warm
program cache, is the one reported. Needs only the standard library.
"""
import argparse, json, os, subprocess, tempfile

here = os.path.dirname(os.path.abspath(__file__))
p = argparse.ArgumentParser()
p.add_argument("--strata", default=os.path.join(here, "..", "build", "strata"))
p.add_argument("--samples", default="4194304")
p.add_argument("--samplers", default="plain,stratified,latin,sobol")
p.add_argument("configs", nargs="*", default=[os.path.join(here, "gains", "smooth2d.toml")])
a = p.parse_args()

samplers = a.samplers.split(",")
res = {}
with tempfile.TemporaryDirectory() as tmp:
    for s in samplers:
        out = os.path.join(tmp, s)
        for _ in range(2):
            subprocess.run([a.strata, "run", *a.configs, "--sampler", s, "--samples", a.samples,
                            "--seed", "1", "--quiet", "--out", out], check=True)
        for f in sorted(os.listdir(out)):
            r = json.load(open(os.path.join(out, f)))
            res.setdefault(r["name"], {})[s] = r

print(f"{'job':12} {'sampler':11} {'samples':>9} {'stderr':>10} {'gain':>9} "
      f"{'time gain':>10} {'|err|/se':>8}")
for name, by in res.items():
    base = by.get("plain")
    for s in samplers:
        r = by[s]
        se = r["stderr"]
        gain = base["stderr"] / se if base and se else float("nan")
        tgain = r["efficiency"] / base["efficiency"] if base and r["efficiency"] else float("nan")
        z = abs(r["error"]) / se if "error" in r and se else float("nan")
        print(f"{name:12} {s:11} {r['samples']:9d} {se:10.3g} {gain:9.3g} {tgain:10.3g} {z:8.2f}")
