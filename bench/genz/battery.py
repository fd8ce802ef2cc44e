#!/usr/bin/env python3
"""bench/genz/battery.py -- strata's samplers against GSL and the vegas
package on Genz batteries drawn fresh from their seeds.

Usage: bench/genz/battery.py --battery SEEDS [--calls 4194304] [--seeds 5]
           [--quick] [--dims LIST] [--difficulty LIST] [--methods LIST]
           [--only NAMES] [--strata-keys TOML] [--build build] [--json OUT]
  (bench/genz/run.sh builds what it needs and makes bench/.venv first)

--battery takes battery seeds, repeated or as a list (--battery 11,12,13):
each integer draws a battery (bench/genz/families.py says how): Genz's six
families (oscillatory, product peak, corner peak, Gaussian, continuous,
discontinuous), each at three distinct dimensions drawn from 2..10 (or at
--dims), with a_i uniform and scaled so that sum a_i is the family's
difficulty (--difficulty, default 9,7,2,7,8,4 in that order) and u_i
uniform in [0.1, 0.9]; then a narrow 10-d Gaussian peak (widths 0.01-0.05
per axis, at a random centre) and a bimodal 4-d pair of Gaussian peaks of
unequal weights. 20 integrals, each named family_d, with exact values.
`--battery genz2026` is the fixed battery of the first measurements
(d = 2, 5, 8 and Genz's own difficulty scaling), for reproducing them.
A figure means something of strata only on batteries that were not used
while tuning it: draw new seeds for figures.

Every method integrates each integrand with CALLS function calls, once per
seed 1 .. SEEDS, as its own process:
  gsl-plain, gsl-miser   build/bench/genz_gsl (GSL, one thread), one call
                         of CALLS, default parameters
  gsl-vegas              GSL's example loop, as genz_gsl has always run it:
                         a warm-up of CALLS/10 that is dropped, then the
                         rest in one stage-1 call of 5 iterations
  gsl-vegas-onepass      one gsl_monte_vegas_integrate call of CALLS,
                         default parameters
  py-vegas               the vegas package (bench/genz/py_vegas_run.py):
                         10 iterations of CALLS/20 that only adapt, then 10
                         averaged; numpy batch integrand
  strata-plain, -stratified, -sobol, -vegas
                         build/strata run JOB.toml --sampler X: a one-job
                         config, the sampler's default keys, double precision
For each integrand and seed every method runs back to back, the order
rotated by one from one (integrand, seed) to the next, so that the machine's
noise falls on all methods alike.

Two times per run: whole process, the wall time from starting the method's
process to its exit (strata: start-up, its worker process, its kernel
loaded from a warm program cache, sampling and writing the result;
genz_gsl and py_vegas_run.py likewise with their start-up and imports).
The cache is warmed by one untimed pass over the battery at CALLS, which
builds every strata kernel and also has PoCL compile the variant of each
for the timed runs' launch sizes: PoCL compiles one per launch shape at
its first launch, for a second or more, and caches it apart from strata's
cache. The other time is integration only (strata: the result's
`seconds`; GSL: its integrate calls; py-vegas: its two integrator
calls). Efficiency is 1/(sigma^2 t)
with the reported sigma, except that a run whose estimate is more than 5
of its sigmas from the exact value (sigma = 0 included) missed, and counts
as efficiency 0, for every method alike: a wrong result with a tiny sigma
would otherwise look the best.

The report, per battery and over all of them: per integrand and method the
median efficiency over seeds, and the ratio of strata-vegas's to each of
gsl-vegas, gsl-vegas-onepass, py-vegas and strata-stratified; per peer the
worst (smallest) ratio and the median over integrands; per method the
coverage of the 95% intervals and the count of |z| > 5, and for
strata-vegas the same among the estimates it does not flag `reliable:
false`. The per-integrand table is sorted by each integrand's worst
ratio. Beside it, the same ratios by the actual error, which no method's
sigma enters: efficiency 1/(mean squared error over the seeds x median
whole-process time), per peer the median and the worst, and per integrand
the worst ("by error"); with few seeds it is noisy (3 seeds: a squared
error's mean is good to a factor of about 2), but a peer whose sigma is
too small gains nothing by it. --json OUT writes every run, the
batteries and the summary.
"""
import argparse
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", ".."))
sys.path.insert(0, here)
import families  # noqa: E402

METHODS = ["gsl-plain", "gsl-miser", "gsl-vegas", "gsl-vegas-onepass", "py-vegas",
           "strata-plain", "strata-stratified", "strata-sobol", "strata-vegas"]
SUBJECT = "strata-vegas"
PEERS = ["gsl-vegas", "gsl-vegas-onepass", "py-vegas", "strata-stratified"]
SHORT = {"gsl-vegas": "gsl-vegas", "gsl-vegas-onepass": "gsl-1pass", "py-vegas": "py-vegas",
         "strata-stratified": "stratified"}
QUICK_CALLS, QUICK_SEEDS = 1 << 18, 2
MISS_Z = 5  # a run this many sigmas off counts as a miss: efficiency 0


class Failed(Exception):
    """A method's process failed: the command and what it said."""


def run_timed(cmd):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise Failed(f"{' '.join(cmd)} exited {p.returncode}:\n{p.stderr.strip()}")
    return p.stdout, wall


def run_gsl(exe, files, method, calls, seed):
    out, wall = run_timed([exe, files["gsl"], method, str(calls), str(seed)])
    name, _, _, est, err, chi2, t, n = out.strip().split("\t")
    return {"estimate": float(est), "sigma": float(err), "chi2_dof": float(chi2),
            "seconds": float(t), "wall": wall, "calls": int(n)}


def run_py_vegas(files, calls, seed):
    out, wall = run_timed([sys.executable, os.path.join(here, "py_vegas_run.py"), files["json"],
                           str(calls), str(seed)])
    r = json.loads(out)
    r["wall"] = wall
    return r


def run_strata(exe, files, g, sampler, calls, seed, out):
    shutil.rmtree(out, ignore_errors=True)
    _, wall = run_timed([exe, "run", files["toml"], "--sampler", sampler, "--samples", str(calls),
                         "--seed", str(seed), "--quiet", "--out", out])
    with open(os.path.join(out, g["name"] + ".json")) as f:
        r = json.load(f)
    row = {"estimate": r["estimate"], "sigma": r["stderr"], "seconds": r["seconds"], "wall": wall,
           "calls": r["samples"], "kernel_cache": r["kernel_cache"]}
    if sampler == "vegas":
        row.update(chi2_dof=r["chi2_dof"], reliable=r["reliable"])
    return row


def zscore(r):
    d = r["estimate"] - r["exact"]
    if r["sigma"] > 0:
        return d / r["sigma"]
    return 0.0 if d == 0 else math.copysign(math.inf, d)


def efficiency(r, t):
    """1/(sigma^2 t); 0 for a run that missed, more than MISS_Z of its own
    sigmas from the exact value (sigma = 0 included): a wrong result with a
    small sigma is worth nothing, however small the sigma."""
    if abs(r["z"]) > MISS_Z:
        return 0.0
    return 1 / (r["sigma"] ** 2 * t) if r["sigma"] > 0 else math.inf


def ratio(a, b):
    if b == 0:
        return math.inf if a > 0 else math.nan
    return a / b if not (math.isinf(a) and math.isinf(b)) else math.nan


def method_stats(rows):
    z = [abs(r["z"]) for r in rows]
    out = {"runs": len(rows), "coverage": sum(x <= 1.96 for x in z) / len(z),
           "z_over_5": sum(x > 5 for x in z),
           "median_wall": statistics.median(r["wall"] for r in rows),
           "median_seconds": statistics.median(r["seconds"] for r in rows)}
    if rows and "reliable" in rows[0]:
        ok = [abs(r["z"]) for r in rows if r["reliable"]]
        out.update(flagged=len(rows) - len(ok),
                   coverage_unflagged=sum(x <= 1.96 for x in ok) / len(ok) if ok else math.nan,
                   z_over_5_unflagged=sum(x > 5 for x in ok))
    return out


def summarize(batteries, rows, methods):
    """Per integrand: each method's medians over seeds and strata-vegas's
    ratios to the peers; per battery and over all: the peers' worst and
    median ratios and each method's coverage."""
    by = {}
    for r in rows:
        by.setdefault((r["battery"], r["name"]), {}).setdefault(r["method"], []).append(r)
    per = []
    for label, gs in batteries:
        for g in gs:
            ms = by[(label, g["name"])]
            e = {"battery": label, "name": g["name"], "family": g["family"], "d": g["d"],
                 "exact": g["exact"], "methods": {}}
            for m, rs in ms.items():
                e["methods"][m] = {
                    "efficiency_wall": statistics.median(efficiency(r, r["wall"]) for r in rs),
                    "efficiency_integration": statistics.median(efficiency(r, r["seconds"])
                                                                for r in rs),
                    "median_wall": statistics.median(r["wall"] for r in rs),
                    "median_seconds": statistics.median(r["seconds"] for r in rs),
                    "max_abs_z": max(abs(r["z"]) for r in rs)}
                # By the actual error instead of the reported one: 1/(mean
                # squared error over the seeds x the median whole-process
                # time). No method's sigma enters it, honest or not.
                mse = statistics.fmean((r["estimate"] - r["exact"]) ** 2 for r in rs)
                t = e["methods"][m]["median_wall"]
                e["methods"][m]["efficiency_error_wall"] = 1 / (mse * t) if mse > 0 else math.inf
                if m == SUBJECT:
                    e["methods"][m]["flagged"] = sum(not r["reliable"] for r in rs)
            for kind in ("wall", "integration", "error_wall"):
                e[f"ratios_{kind}"] = {}
                if SUBJECT in ms:
                    s = e["methods"][SUBJECT][f"efficiency_{kind}"]
                    for p in PEERS:
                        if p in ms:
                            e[f"ratios_{kind}"][p] = ratio(s, e["methods"][p][f"efficiency_{kind}"])
            ws = [v for v in e["ratios_wall"].values() if not math.isnan(v)]
            e["worst_ratio_wall"] = min(ws) if ws else math.nan
            we = [v for v in e["ratios_error_wall"].values() if not math.isnan(v)]
            e["worst_ratio_error_wall"] = min(we) if we else math.nan
            per.append(e)
    groups = {}
    for label in [b for b, _ in batteries] + (["all"] if len(batteries) > 1 else []):
        sel = [e for e in per if label in ("all", e["battery"])]
        rsel = [r for r in rows if label in ("all", r["battery"])]
        grp = {"integrands": len(sel), "methods": {}, "ratios": {}}
        for m in methods:
            grp["methods"][m] = method_stats([r for r in rsel if r["method"] == m])
        for kind in ("wall", "integration", "error_wall"):
            grp["ratios"][kind] = {}
            for p in PEERS:
                vals = [(e[f"ratios_{kind}"][p], e) for e in sel
                        if p in e[f"ratios_{kind}"] and not math.isnan(e[f"ratios_{kind}"][p])]
                if not vals:
                    continue
                worst, we = min(vals, key=lambda v: v[0])
                grp["ratios"][kind][p] = {
                    "min": worst, "min_integrand": f"{we['battery']}:{we['name']}",
                    "median": statistics.median(v for v, _ in vals)}
        groups[label] = grp
    return per, groups


def fmt(v):
    if isinstance(v, float) and (math.isinf(v) or math.isnan(v)):
        return str(v)
    return f"{v:.3g}"


def report(a, batteries, per, groups, methods):
    labels = ", ".join(b for b, _ in batteries)
    print(f"Genz batteries {labels}: {sum(len(gs) for _, gs in batteries)} integrands; "
          f"{a.calls} calls; seeds 1..{a.seeds}")
    print("efficiency 1/(sigma^2 t): t the whole process (wall) or the integration alone (int)\n")
    for label, grp in groups.items():
        title = "all batteries" if label == "all" else f"battery {label}"
        print(f"== {title}: {grp['integrands']} integrands")
        print(f"  {'method':18}{'runs':>6}{'coverage':>10}{'|z|>5':>7}{'median wall':>13}"
              f"{'median int':>12}")
        for m in methods:
            s = grp["methods"][m]
            print(f"  {m:18}{s['runs']:>6}{s['coverage']:>10.3f}{s['z_over_5']:>7}"
                  f"{s['median_wall']:>12.3f}s{s['median_seconds']:>11.3f}s")
            if "flagged" in s:
                print(f"  {'':18}{s['flagged']} flagged unreliable; among the unflagged: coverage "
                      f"{s['coverage_unflagged']:.3f}, |z| > 5: {s['z_over_5_unflagged']}")
        if grp["ratios"]["wall"]:
            print(f"  {SUBJECT} / peer{'':8}{'whole process: median':>22}{'worst':>10}  "
                  f"{'(integrand)':30}{'integration: median':>20}{'worst':>10}")
            for p in PEERS:
                w, i = grp["ratios"]["wall"].get(p), grp["ratios"]["integration"].get(p)
                if not w:
                    continue
                print(f"    {p:23}{fmt(w['median']):>9}{fmt(w['min']):>10}  "
                      f"{'(' + w['min_integrand'] + ')':30}{fmt(i['median']):>20}"
                      f"{fmt(i['min']):>10}")
            print(f"  by the actual error (1/(mean (estimate - exact)^2 t), t the whole process):")
            for p in PEERS:
                x = grp["ratios"]["error_wall"].get(p)
                if x:
                    print(f"    {p:23}{fmt(x['median']):>9}{fmt(x['min']):>10}  "
                          f"{'(' + x['min_integrand'] + ')':30}")
        print()
    peers = [p for p in PEERS if any(p in e["ratios_wall"] for e in per)]
    if not peers:
        return
    print(f"per integrand: {SUBJECT}'s median efficiency over seeds / the peer's, worst first")
    cols = "".join(f"{SHORT[p]:>11}" for p in peers)
    w = len(cols)
    print(f"{'':36}|{' whole process':{w}} |{' integration only':{w}} |")
    print(f"{'battery':>10} {'integrand':17}{'worst':>8} |{cols} |{cols} |{'flagged':>8}"
          f"{'max|z|':>8}{'by error':>10}")
    for e in sorted(per, key=lambda e: (math.isnan(e["worst_ratio_wall"]), e["worst_ratio_wall"])):
        sv = e["methods"].get(SUBJECT, {})
        print(f"{e['battery']:>10} {e['name']:17}{fmt(e['worst_ratio_wall']):>8} |"
              + "".join(f"{fmt(e['ratios_wall'][p]):>11}" for p in peers) + " |"
              + "".join(f"{fmt(e['ratios_integration'][p]):>11}" for p in peers) + " |"
              + f"{sv.get('flagged', ''):>8}{fmt(sv.get('max_abs_z', math.nan)):>8}"
              + f"{fmt(e['worst_ratio_error_wall']):>10}")


def machine():
    cpu = ""
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), "")
    except OSError:
        pass
    return {"cpu": cpu, "cpus": os.cpu_count(), "system": platform.platform(),
            "python": platform.python_version()}


def plain_json(v):
    """v with its non-finite floats as strings ("inf", "-inf", "nan"), which
    strict JSON readers take."""
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    if isinstance(v, dict):
        return {k: plain_json(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain_json(x) for x in v]
    return v


def write_atomically(path, obj):
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".battery-", suffix=".json")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(plain_json(obj), f, indent=1, allow_nan=False)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--battery", action="append", default=[],
                   help="battery seeds, repeated or comma-separated (11,12,13), or genz2026")
    p.add_argument("--calls", type=int, help="function calls per integral (default 2^22)")
    p.add_argument("--seeds", type=int, help="runs per integrand and method, seeds 1..N "
                                             "(default 5)")
    p.add_argument("--quick", action="store_true",
                   help=f"a smoke run: {QUICK_CALLS} calls and {QUICK_SEEDS} seeds unless given")
    p.add_argument("--dims", help="the families' dimensions instead of three drawn, e.g. 3,6,10")
    p.add_argument("--difficulty", help="sum a_i per family, six numbers (default 9,7,2,7,8,4)")
    p.add_argument("--methods", default=",".join(METHODS))
    p.add_argument("--only", help="a comma-separated subset of the integrands, e.g. gaussian_7")
    p.add_argument("--strata-keys", default="",
                   help="extra TOML lines for every strata job, e.g. 'alpha = 1.5'")
    p.add_argument("--build", default=os.path.join(root, "build"))
    p.add_argument("--json", help="write every run, the batteries and the summary here")
    a = p.parse_args()

    a.calls = a.calls if a.calls is not None else (QUICK_CALLS if a.quick else 1 << 22)
    a.seeds = a.seeds if a.seeds is not None else (QUICK_SEEDS if a.quick else 5)
    if a.calls < 20000:
        p.error(f"--calls {a.calls}: at least 20000 (py-vegas's iterations take calls/20 each)")
    if a.seeds < 1:
        p.error(f"--seeds {a.seeds}: at least 1")
    labels = [s.strip() for b in a.battery for s in b.split(",") if s.strip()]
    if not labels:
        p.error("--battery: give battery seeds, e.g. --battery 11,12,13 while working and, for "
                "figures, seeds not used while tuning (fresh ones: s=$(date +%s); --battery "
                "$s,$((s+1)),$((s+2))), or --battery genz2026 for the old fixed battery")
    for s in labels:
        if s != families.OLD and not (s.isdigit() and int(s) < 2 ** 63):
            p.error(f"--battery {s}: a battery is a non-negative integer seed or "
                    f"{families.OLD}")
    if len(set(labels)) != len(labels):
        p.error(f"--battery {','.join(labels)}: a battery is named twice")
    a.labels = labels
    if a.dims:
        try:
            a.dims = [int(x) for x in a.dims.split(",")]
        except ValueError:
            p.error(f"--dims {a.dims}: a comma-separated list of integers, e.g. 3,6,10")
        if not all(2 <= d <= 10 for d in a.dims):
            p.error(f"--dims {','.join(map(str, a.dims))}: each dimension in 2..10")
    difficulty = None
    if a.difficulty:
        try:
            v = [float(x) for x in a.difficulty.split(",")]
        except ValueError:
            v = []
        if len(v) != 6 or not all(0 < x < 1e3 for x in v):
            p.error(f"--difficulty {a.difficulty}: six positive numbers, one per family in the "
                    f"order {','.join(families.FAMILIES)}")
        difficulty = dict(zip(families.FAMILIES, v))
    a.methods = a.methods.split(",")
    for m in a.methods:
        if m not in METHODS:
            p.error(f"--methods: unknown method {m} (known: {','.join(METHODS)})")
    if len(set(a.methods)) != len(a.methods):
        p.error("--methods: a method is named twice")
    batteries = [(s, families.battery(s, a.dims, difficulty)) for s in labels]
    if a.only:
        keep = set(a.only.split(","))
        known = {g["name"] for _, gs in batteries for g in gs}
        if keep - known:
            p.error(f"--only: no integrand {', '.join(sorted(keep - known))} in these batteries "
                    f"(they have {', '.join(sorted(known))})")
        batteries = [(s, [g for g in gs if g["name"] in keep]) for s, gs in batteries]
        batteries = [(s, gs) for s, gs in batteries if gs]
    a.strata = os.path.join(a.build, "strata")
    a.gsl = os.path.join(a.build, "bench", "genz_gsl")
    if any(m.startswith("strata-") for m in a.methods) and not os.access(a.strata, os.X_OK):
        p.error(f"--build {a.build}: no strata executable; build it (cmake --build "
                f"{a.build} --target strata) or run bench/genz/run.sh")
    if any(m.startswith("gsl-") for m in a.methods) and not os.access(a.gsl, os.X_OK):
        p.error(f"--build {a.build}: no bench/genz_gsl; install GSL (apt-get install "
                f"libgsl-dev), reconfigure and build the genz_gsl target, or run bench/genz/run.sh")
    if "py-vegas" in a.methods:
        try:
            import vegas  # noqa: F401
            import gvar  # noqa: F401
        except ImportError:
            p.error("py-vegas needs the vegas package: run bench/genz/run.sh, which makes "
                    "bench/.venv, or leave py-vegas out of --methods")
    if a.json and not os.path.isdir(os.path.dirname(os.path.abspath(a.json))):
        p.error(f"--json {a.json}: its directory does not exist")
    return a, batteries


def versions(a):
    v = {}
    if any(m.startswith("strata-") for m in a.methods):
        v["strata"] = subprocess.run([a.strata, "--version"], capture_output=True,
                                     text=True).stdout.strip()
    if "py-vegas" in a.methods:
        import gvar
        import numpy
        import vegas
        v.update(vegas=vegas.__version__, gvar=gvar.__version__, numpy=numpy.__version__)
    if any(m.startswith("gsl-") for m in a.methods):
        gc = shutil.which("gsl-config")
        if gc:
            v["gsl"] = subprocess.run([gc, "--version"], capture_output=True,
                                      text=True).stdout.strip()
    return v


def main():
    a, batteries = parse_args()
    for _, gs in batteries:
        for g in gs:
            g["exact"] = families.exact(g)
    methods = a.methods
    rows = []
    t_start = time.perf_counter()
    turn = 0
    with tempfile.TemporaryDirectory(prefix="strata-genz-") as tmp:
        out = os.path.join(tmp, "out")
        try:
            for label, gs in batteries:
                bdir = os.path.join(tmp, label)
                os.makedirs(bdir)
                files = {}
                for g in gs:
                    base = os.path.join(bdir, g["name"])
                    files[g["name"]] = {"gsl": base + ".gsl", "json": base + ".json",
                                        "toml": base + ".toml"}
                    with open(base + ".gsl", "w") as f:
                        f.write(families.gsl_line(g))
                    with open(base + ".json", "w") as f:
                        json.dump(g, f)
                    with open(base + ".toml", "w") as f:
                        f.write(families.strata_job(g, a.calls, a.strata_keys))
                # one untimed pass at the same calls builds every strata kernel of
                # the battery, and PoCL's work-group functions for those launch sizes
                warm = os.path.join(bdir, "all.toml")
                with open(warm, "w") as f:
                    f.write("".join(families.strata_job(g, a.calls, a.strata_keys) for g in gs))
                # and one of each other method, so that its files are in the page cache
                for m in methods:
                    if m.startswith("gsl-"):
                        run_gsl(a.gsl, files[gs[0]["name"]], m[4:], 20000, 0)
                    elif m == "py-vegas":
                        run_py_vegas(files[gs[0]["name"]], 20000, 0)
                    else:
                        t0 = time.perf_counter()
                        shutil.rmtree(out, ignore_errors=True)
                        run_timed([a.strata, "run", warm, "--sampler", m[7:], "--samples",
                                   str(a.calls), "--quiet", "--out", out])
                        print(f"# battery {label}: {m} kernels ready in "
                              f"{time.perf_counter() - t0:.1f} s", file=sys.stderr)
                for i, g in enumerate(gs):
                    t0 = time.perf_counter()
                    for seed in range(1, a.seeds + 1):
                        k = turn % len(methods)
                        turn += 1
                        for pos, m in enumerate(methods[k:] + methods[:k]):
                            fl = files[g["name"]]
                            if m.startswith("gsl-"):
                                r = run_gsl(a.gsl, fl, m[4:], a.calls, seed)
                            elif m == "py-vegas":
                                r = run_py_vegas(fl, a.calls, seed)
                            else:
                                r = run_strata(a.strata, fl, g, m[7:], a.calls, seed, out)
                            r.update(battery=label, name=g["name"], family=g["family"],
                                     d=g["d"], method=m, seed=seed, position=pos,
                                     exact=g["exact"])
                            r["z"] = zscore(r)
                            rows.append(r)
                    print(f"# battery {label} [{i + 1}/{len(gs)}] {g['name']}: "
                          f"{time.perf_counter() - t0:.1f} s", file=sys.stderr)
        except Failed as e:
            sys.exit(f"battery.py: {e}")
    compiled = [r for r in rows if r.get("kernel_cache") == "compiled"]
    if compiled:
        print(f"# warning: {len(compiled)} timed strata runs compiled their kernel (the warm "
              f"pass missed it): their whole-process times include a build", file=sys.stderr)
    print(f"# {len(rows)} runs in {time.perf_counter() - t_start:.0f} s", file=sys.stderr)
    per, groups = summarize(batteries, rows, methods)
    report(a, batteries, per, groups, methods)
    if a.json:
        write_atomically(a.json, {
            "calls": a.calls, "seeds": a.seeds, "batteries": [b for b, _ in batteries],
            "methods": methods, "machine": machine(), "versions": versions(a),
            "integrands": [dict(g, battery=label) for label, gs in batteries for g in gs],
            "runs": rows, "per_integrand": per, "summary": groups})


if __name__ == "__main__":
    main()
