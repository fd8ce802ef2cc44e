#!/usr/bin/env python3
"""bench/genz/battery.py -- strata's samplers against GSL and Python vegas on
the Genz battery.

Usage: bench/genz/battery.py [--calls 4194304] [--seeds 10] [--build build]
                             [--methods LIST] [--json OUT.json]

The battery: Genz's six families (oscillatory, product peak, corner peak,
Gaussian, continuous, discontinuous; A. Genz, "A package for testing multiple
integration subroutines", in Numerical Integration, Reidel 1987) at d = 2, 5
and 8 over [0, 1]^d: 18 integrals with exact values. Their parameters a_i are
uniform on (0, 1) and then scaled so that sum a_i = h / d^e with Genz's
difficulty h = (110, 600, 600, 100, 150, 100) and exponent e = (1.5, 2, 2, 1,
2, 2) per family, as in his test package; the shifts u_i are uniform on
(0, 1). Both come from numpy's generator with seed 2026, so the battery is
fixed.

Every method integrates each of the 18 with CALLS function calls, once per
seed 1 .. SEEDS:
  gsl-plain, gsl-miser, gsl-vegas   build/bench/genz_gsl (GSL, one thread;
                                    vegas as in GSL's example: a warm-up of
                                    CALLS/10, then 9/10 in 5 iterations)
  py-vegas                          the vegas package (needs bench/.venv,
                                    made by bench/genz/run.sh): nitn=5 to adapt,
                                    then nitn=10 averaged, neval = CALLS/15
  strata-plain, strata-sobol,       build/strata run --sampler X, default keys
  strata-vegas                      (vegas: 5 warm-up iterations, then 2 averaged
                                    in 2 dimensions, 5 in more)
and the report gives per method, over the battery: the coverage of the
reported 95% intervals (|est - exact| <= 1.96 sigma), the median relative
error at equal calls, and the median over integrands of the efficiency
1/(sigma^2 t), each integrand's efficiency being its median over seeds, as a
ratio to GSL plain and to GSL vegas. t is the integration's own wall time
(strata: its result's `seconds`, without start-up or kernel builds).
"""
import argparse, fractions, itertools, json, math, os, statistics, subprocess, sys, tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, "..", ".."))

FAMILIES = ["oscillatory", "product_peak", "corner_peak", "gaussian", "continuous",
            "discontinuous"]
DIFFICULTY = {"oscillatory": (110, 1.5), "product_peak": (600, 2.0), "corner_peak": (600, 2.0),
              "gaussian": (100, 1.0), "continuous": (150, 2.0), "discontinuous": (100, 2.0)}
DIMS = [2, 5, 8]


def make_battery():
    """The 18 integrands: dicts of name, family, d, a, u."""
    import random
    rng = random.Random(2026)  # the standard library's, so the battery needs no numpy
    out = []
    for fam in FAMILIES:
        for d in DIMS:
            a = [rng.random() for _ in range(d)]
            u = [rng.random() for _ in range(d)]
            h, e = DIFFICULTY[fam]
            scale = h / d ** e / sum(a)
            a = [x * scale for x in a]
            out.append({"name": f"{fam}_{d}", "family": fam, "d": d, "a": a, "u": u})
    return out


def exact(g):
    """Closed forms of the six families over [0, 1]^d."""
    fam, d, a, u = g["family"], g["d"], g["a"], g["u"]
    if fam == "oscillatory":
        p = complex(math.cos(2 * math.pi * u[0]), math.sin(2 * math.pi * u[0]))
        for ai in a:
            p *= (complex(math.cos(ai), math.sin(ai)) - 1) / complex(0, ai)
        return p.real
    if fam == "product_peak":
        return math.prod(ai * (math.atan(ai * (1 - ui)) + math.atan(ai * ui))
                         for ai, ui in zip(a, u))
    if fam == "corner_peak":
        # Inclusion-exclusion over the cube's corners, in exact rationals:
        # (1 / (d! prod a)) sum_S (-1)^|S| / (1 + sum_S a).
        fa = [fractions.Fraction(x) for x in a]
        s = fractions.Fraction(0)
        for k in range(d + 1):
            for S in itertools.combinations(range(d), k):
                s += fractions.Fraction((-1) ** k) / (1 + sum(fa[i] for i in S))
        return float(s / (math.factorial(d) * math.prod(fa)))
    if fam == "gaussian":
        return math.prod(math.sqrt(math.pi) / (2 * ai) * (math.erf(ai * (1 - ui)) + math.erf(ai * ui))
                         for ai, ui in zip(a, u))
    if fam == "continuous":
        return math.prod((2 - math.exp(-ai * ui) - math.exp(-ai * (1 - ui))) / ai
                         for ai, ui in zip(a, u))
    # discontinuous: zero unless x0 <= u0 and x1 <= u1
    p = 1.0
    for i, ai in enumerate(a):
        top = u[i] if i < 2 else 1.0
        p *= math.expm1(ai * top) / ai
    return p


def lit(v):
    return repr(float(v))


def opencl_body(g):
    """The integrand as an OpenCL C body over x[0..d-1], constants inlined."""
    fam, d, a, u = g["family"], g["d"], g["a"], g["u"]
    L = []
    ax = " + ".join(f"{lit(a[i])} * x[{i}]" for i in range(d))  # a.x
    if fam == "oscillatory":
        L.append("real s = " + ax + ";")
        L.append(f"return cos({lit(2 * math.pi * u[0])} + s);")
    elif fam == "product_peak":
        L.append("real p = 1, t;")
        for i in range(d):
            L.append(f"t = x[{i}] - {lit(u[i])}; p *= 1 / ({lit(1 / a[i] ** 2)} + t * t);")
        L.append("return p;")
    elif fam == "corner_peak":
        L.append("real s = 1 + " + ax + ";")
        L.append("real s2 = s * s, s4 = s2 * s2;")
        # (1 + a.x)^-(d+1) by multiplications, which vectorize
        pw = {2: "s2 * s", 5: "s4 * s2", 8: "s4 * s4 * s"}[d]
        L.append(f"return 1 / ({pw});")
    elif fam == "gaussian":
        L.append("real s = 0, t;")
        for i in range(d):
            L.append(f"t = {lit(a[i])} * (x[{i}] - {lit(u[i])}); s += t * t;")
        L.append("return exp(-s);")
    elif fam == "continuous":
        L.append("real s = " + " + ".join(f"{lit(a[i])} * fabs(x[{i}] - {lit(u[i])})"
                                        for i in range(d)) + ";")
        L.append("return exp(-s);")
    else:
        L.append("real s = " + ax + ";")
        L.append(f"return (x[0] > {lit(u[0])} || x[1] > {lit(u[1])}) ? (real)0 : exp(s);")
    return "\n  ".join(L)


def numpy_f(g):
    import numpy as np
    fam, d = g["family"], g["d"]
    a, u = np.array(g["a"]), np.array(g["u"])
    if fam == "oscillatory":
        return lambda x: np.cos(2 * math.pi * u[0] + x @ a)
    if fam == "product_peak":
        return lambda x: np.prod(1 / (1 / a ** 2 + (x - u) ** 2), axis=1)
    if fam == "corner_peak":
        return lambda x: (1 + x @ a) ** (-(d + 1))
    if fam == "gaussian":
        return lambda x: np.exp(-np.sum((a * (x - u)) ** 2, axis=1))
    if fam == "continuous":
        return lambda x: np.exp(-np.sum(a * np.abs(x - u), axis=1))
    return lambda x: np.where((x[:, 0] > u[0]) | (x[:, 1] > u[1]), 0.0, np.exp(x @ a))


def run_gsl(build, battery_file, method, calls, seeds):
    exe = os.path.join(build, "bench", "genz_gsl")
    out = subprocess.run([exe, battery_file, method, str(calls), str(seeds)], check=True,
                         capture_output=True, text=True).stdout
    rows = []
    for line in out.splitlines():
        name, m, seed, est, err, chi2, t, n = line.split("\t")
        rows.append({"name": name, "seed": int(seed), "estimate": float(est),
                     "sigma": float(err), "chi2_dof": float(chi2), "seconds": float(t),
                     "calls": int(n)})
    return rows


def run_py_vegas(battery, calls, seeds):
    import numpy as np
    import vegas
    rows = []
    for g in battery:
        f = vegas.lbatchintegrand(numpy_f(g))
        for seed in range(1, seeds + 1):
            np.random.seed(seed)
            t0 = time.perf_counter()
            integ = vegas.Integrator([[0, 1]] * g["d"])
            integ(f, nitn=5, neval=calls // 15)
            r = integ(f, nitn=10, neval=calls // 15)
            t = time.perf_counter() - t0
            rows.append({"name": g["name"], "seed": seed, "estimate": r.mean, "sigma": r.sdev,
                         "chi2_dof": r.chi2 / r.dof if r.dof else 0.0, "q": r.Q, "seconds": t})
    return rows


def run_strata(build, config, sampler, calls, seeds, tmp):
    exe = os.path.join(build, "strata")
    rows = []
    for seed in range(1, seeds + 1):
        out = os.path.join(tmp, f"{sampler}-{seed}")
        subprocess.run([exe, "run", config, "--sampler", sampler, "--samples", str(calls),
                        "--seed", str(seed), "--quiet", "--out", out], check=True)
        for f in sorted(os.listdir(out)):
            r = json.load(open(os.path.join(out, f)))
            rows.append({"name": r["name"], "seed": seed, "estimate": r["estimate"],
                         "sigma": r["stderr"], "chi2_dof": r.get("chi2_dof", 0.0),
                         "reliable": r.get("reliable", True), "seconds": r["seconds"]})
    return rows


def summarize(battery, results):
    ex = {g["name"]: exact(g) for g in battery}
    eff = {}  # method -> name -> median efficiency
    report = {}
    for m, rows in results.items():
        by = {}
        for r in rows:
            by.setdefault(r["name"], []).append(r)
        cover = [abs(r["estimate"] - ex[r["name"]]) <= 1.96 * r["sigma"] for r in rows]
        rel = [abs(r["estimate"] - ex[r["name"]]) / abs(ex[r["name"]]) for r in rows]
        eff[m] = {n: statistics.median(1 / (r["sigma"] ** 2 * r["seconds"]) if r["sigma"] > 0
                                       else math.inf for r in rs) for n, rs in by.items()}
        rep = {"coverage": sum(cover) / len(cover), "runs": len(rows),
               "median_rel_error": statistics.median(rel),
               "median_seconds": statistics.median(r["seconds"] for r in rows)}
        if any("reliable" in r for r in rows):
            ok = [c for c, r in zip(cover, rows) if r.get("reliable", True)]
            rep["flagged_unreliable"] = len(rows) - len(ok)
            rep["coverage_reliable"] = sum(ok) / len(ok) if ok else float("nan")
        report[m] = rep
    for m in results:
        for base in ("gsl-plain", "gsl-vegas"):
            if base in eff:
                ratios = [eff[m][n] / eff[base][n] for n in eff[m] if n in eff[base]]
                report[m][f"efficiency_vs_{base}"] = statistics.median(ratios)
    per = {}
    for m in results:
        for n, e in eff[m].items():
            per.setdefault(n, {})[m] = e
    return report, per


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--calls", type=int, default=4194304)
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--build", default=os.path.join(root, "build"))
    p.add_argument("--methods", default="gsl-plain,gsl-miser,gsl-vegas,py-vegas,strata-plain,"
                                        "strata-sobol,strata-vegas")
    p.add_argument("--json", help="write every run and the summary here")
    p.add_argument("--only", help="a comma-separated subset of the integrands, e.g. gaussian_8")
    p.add_argument("--reuse", help="take the runs of methods not in --methods from this --json "
                                   "file of an earlier run (same calls and seeds)")
    p.add_argument("--strata-keys", default="",
                   help="extra TOML lines for every strata job, e.g. 'alpha = 1.5'")
    a = p.parse_args()
    battery = make_battery()
    if a.only:
        battery = [g for g in battery if g["name"] in a.only.split(",")]
    methods = a.methods.split(",")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        bfile = os.path.join(tmp, "battery.txt")
        with open(bfile, "w") as f:
            for g in battery:
                f.write(" ".join([g["name"], g["family"], str(g["d"])] +
                                 [repr(v) for v in g["a"] + g["u"]]) + "\n")
        config = os.path.join(tmp, "genz.toml")
        with open(config, "w") as f:
            for g in battery:
                f.write(f'[[job]]\nname = "{g["name"]}"\ndims = {g["d"]}\n'
                        f'exact = {exact(g)!r}\nsamples = {a.calls}\n{a.strata_keys}\n'
                        f'integrand = """\n  {opencl_body(g)}\n"""\n\n')
        for m in list(methods):
            t0 = time.perf_counter()
            if m.startswith("gsl-"):
                results[m] = run_gsl(a.build, bfile, m[4:], a.calls, a.seeds)
            elif m == "py-vegas":
                try:
                    results[m] = run_py_vegas(battery, a.calls, a.seeds)
                except ImportError:
                    sys.exit("battery.py: py-vegas needs the vegas package: run bench/genz/run.sh, "
                             "which makes bench/.venv")
            elif m.startswith("strata-"):
                # one untimed pass builds the kernels into the cache
                run_strata(a.build, config, m[7:], 100000, 1, tmp)
                results[m] = run_strata(a.build, config, m[7:], a.calls, a.seeds, tmp)
            print(f"# {m}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    if a.reuse:
        old = json.load(open(a.reuse))
        names = {g["name"] for g in battery}
        for m, rows in old["runs"].items():
            if m not in results:
                results[m] = [r for r in rows if r["name"] in names]
                methods.append(m)
    report, per = summarize(battery, results)
    print(f"Genz battery: 6 families x d = 2, 5, 8; {a.calls} calls; seeds 1..{a.seeds}\n")
    cols = ["coverage", "median_rel_error", "median_seconds", "efficiency_vs_gsl-plain",
            "efficiency_vs_gsl-vegas"]
    print(f"{'method':14}" + "".join(f"{c:>26}" for c in cols) + f"{'flagged':>9}")
    for m in methods:
        r = report[m]
        line = f"{m:14}"
        for c in cols:
            v = r.get(c, float("nan"))
            line += f"{v:26.3g}"
        fl = r.get("flagged_unreliable")
        line += f"{'' if fl is None else fl:>9}"
        print(line)
    if "strata-vegas" in report and "coverage_reliable" in report["strata-vegas"]:
        print(f"\nstrata-vegas coverage among estimates it calls reliable: "
              f"{report['strata-vegas']['coverage_reliable']:.3f}")
    print("\nper integrand: median efficiency 1/(sigma^2 t) relative to gsl-vegas")
    print(f"{'integrand':16}" + "".join(f"{m:>14}" for m in methods))
    for n, by in per.items():
        base = by.get("gsl-vegas")
        print(f"{n:16}" + "".join(f"{(by[m] / base if base else float('nan')):14.3g}"
                                  for m in methods))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"calls": a.calls, "seeds": a.seeds, "summary": report,
                       "battery": [dict(g, exact=exact(g)) for g in battery],
                       "runs": results}, f, indent=1)


if __name__ == "__main__":
    main()
