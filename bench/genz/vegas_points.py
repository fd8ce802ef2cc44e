#!/usr/bin/env python3
"""bench/genz/vegas_points.py -- a vegas job's points = "auto" against
"random" on a battery, per integrand: each one's stderr and z under both,
what "auto" chose (nets on the uniform map, nets through the map, or the
iterations) and the probe's net_gain.

Usage: bench/genz/vegas_points.py BATTERY SEEDS [--build build] [--calls N]
  (e.g. bench/genz/vegas_points.py 42 1,2,3; BATTERY as battery.py takes it)
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
import families  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("battery")
    p.add_argument("seeds")
    p.add_argument("--build", default=os.path.join(here, "..", "..", "build"))
    p.add_argument("--calls", type=int, default=1 << 22)
    a = p.parse_args()
    exe = os.path.join(a.build, "strata")
    label = int(a.battery) if a.battery.isdigit() else a.battery
    print("integrand seed | auto: stderr z chose net_gain | random: stderr z | stderr ratio")
    with tempfile.TemporaryDirectory(prefix="strata-points-") as tmp:
        for g in families.battery(label):
            exact = families.exact(g)
            for seed in (int(s) for s in a.seeds.split(",")):
                row, se = [g["name"], seed], {}
                for points in ("auto", "random"):
                    cfg = os.path.join(tmp, "%s_%s.toml" % (g["name"], points))
                    with open(cfg, "w") as f:
                        f.write(families.strata_job(g, a.calls, "") +
                                'sampler = "vegas"\npoints = "%s"\n' % points)
                    subprocess.run([exe, "run", cfg, "--seed", str(seed), "--out", tmp, "-q"],
                                   check=True)
                    with open(os.path.join(tmp, g["name"] + ".json")) as f:
                        r = json.load(f)
                    sp = r["sampler_params"]
                    se[points] = r["stderr"]
                    row += ["|", "%.3g" % r["stderr"], "%.2f" % ((r["estimate"] - exact) / r["stderr"])]
                    if points == "auto":
                        chose = "iterations" if sp["points"] == "random" else sp["net_map"] + " nets"
                        row += [chose, "%.3g" % sp.get("net_gain", 0)]
                row += ["|", "%.3g" % (se["auto"] / se["random"])]
                print(*row, flush=True)


if __name__ == "__main__":
    main()
