"""bench/genz/families.py -- the integrands of the Genz batteries: how a
battery is drawn from its seed, each integrand's exact value, and the same
integrand written for each method (OpenCL C for strata, numpy for the vegas
package, a line of constants for bench/genz_gsl).

An integrand is a dict: name, family, d and its constants (a and u for
Genz's six families; peaks, a list of {weight, centre, width}, for the
Gaussian sums). Over [0, 1]^d:

  oscillatory    cos(2 pi u_1 + a.x)
  product_peak   prod 1 / (a_i^-2 + (x_i - u_i)^2)
  corner_peak    (1 + a.x)^-(d+1)
  gaussian       exp(-sum a_i^2 (x_i - u_i)^2)
  continuous     exp(-sum a_i |x_i - u_i|)
  discontinuous  exp(a.x) where x_1 <= u_1 and x_2 <= u_2, else 0
  narrow_peak,   sum_k weight_k N(x; centre_k, diag(width_k^2)), normal
  bimodal        densities (each integrates to its weight over R^d)

(A. Genz, "A package for testing multiple integration subroutines", in
Numerical Integration, Reidel 1987, for the six.)

A fresh battery (`draw(seed)`) is a pure function of its seed: each case
draws from its own stream, random.Random("genz battery SEED FAMILY D"),
so one integrand's constants never depend on which other dimensions or
cases were drawn, and the standard library's generator keeps the batteries
the same on every Python 3 (string seeds go through SHA-512). `genz2026`
is the fixed battery of the first measurements (d = 2, 5, 8 and Genz's own
difficulty scaling), kept so that those figures can be reproduced.

Needs no numpy but for numpy_f, which only the vegas package's runs use.
"""
import fractions
import itertools
import math
import random

FAMILIES = ["oscillatory", "product_peak", "corner_peak", "gaussian", "continuous",
            "discontinuous"]
PEAK_FAMILIES = ["narrow_peak", "bimodal"]
# sum a_i of a fresh battery's integrands, per family (issue 15's measurement)
DIFFICULTY = dict(zip(FAMILIES, [9.0, 7.0, 2.0, 7.0, 8.0, 4.0]))
DIM_RANGE = range(2, 11)  # a fresh battery's dimensions, drawn three to a family
DIMS_PER_FAMILY = 3
NARROW_D, NARROW_WIDTH = 10, (0.01, 0.05)   # one peak, widths per axis uniform in this range
BIMODAL_D, BIMODAL_WIDTH = 4, (0.02, 0.06)  # two peaks of unequal weights
SHIFT = (0.1, 0.9)  # the u_i and the peaks' centres, uniform in this range

OLD = "genz2026"
# The old battery's scaling: sum a_i = h / d^e, Genz's own (h, e) per family.
OLD_DIFFICULTY = {"oscillatory": (110, 1.5), "product_peak": (600, 2.0),
                  "corner_peak": (600, 2.0), "gaussian": (100, 1.0), "continuous": (150, 2.0),
                  "discontinuous": (100, 2.0)}


def _uniform(rng, lo_hi):
    lo, hi = lo_hi
    return lo + (hi - lo) * rng.random()


def _draw_dims(seed, family):
    """DIMS_PER_FAMILY distinct dimensions from DIM_RANGE, sorted (a partial
    Fisher-Yates shuffle on rng.random() alone, which every Python 3 draws
    alike)."""
    rng = random.Random(f"genz battery {seed} {family} dims")
    pool = list(DIM_RANGE)
    for i in range(DIMS_PER_FAMILY):
        j = i + int(rng.random() * (len(pool) - i))
        pool[i], pool[j] = pool[j], pool[i]
    return sorted(pool[:DIMS_PER_FAMILY])


def _genz_case(seed, family, d, difficulty):
    rng = random.Random(f"genz battery {seed} {family} {d}")
    a = [rng.random() for _ in range(d)]
    u = [_uniform(rng, SHIFT) for _ in range(d)]
    scale = difficulty / sum(a)
    return {"name": f"{family}_{d}", "family": family, "d": d, "a": [x * scale for x in a],
            "u": u}


def _peak(rng, d, weight, widths):
    return {"weight": weight, "centre": [_uniform(rng, SHIFT) for _ in range(d)],
            "width": [_uniform(rng, widths) for _ in range(d)]}


def _peak_case(seed, family):
    d = NARROW_D if family == "narrow_peak" else BIMODAL_D
    rng = random.Random(f"genz battery {seed} {family} {d}")
    if family == "narrow_peak":
        peaks = [_peak(rng, d, 1.0, NARROW_WIDTH)]
    else:
        w = _uniform(rng, (0.6, 0.85))  # unequal: the lighter peak holds 15-40%
        peaks = [_peak(rng, d, w, BIMODAL_WIDTH), _peak(rng, d, 1 - w, BIMODAL_WIDTH)]
    return {"name": f"{family}_{d}", "family": family, "d": d, "peaks": peaks}


def draw(seed, dims=None, difficulty=None):
    """The fresh battery of integer `seed`: each of the six families at
    `dims` (default: three dimensions drawn per family from DIM_RANGE) with
    sum a_i = difficulty[family] and u_i uniform in SHIFT, then the narrow
    peak and the bimodal pair."""
    difficulty = difficulty or DIFFICULTY
    out = []
    for fam in FAMILIES:
        for d in (sorted(set(dims)) if dims else _draw_dims(seed, fam)):
            out.append(_genz_case(seed, fam, d, difficulty[fam]))
    for fam in PEAK_FAMILIES:
        out.append(_peak_case(seed, fam))
    return out


def old_battery():
    """genz2026: the six families at d = 2, 5, 8, a_i scaled to Genz's
    h / d^e, u_i uniform on (0, 1), from one stream seeded 2026."""
    rng = random.Random(2026)
    out = []
    for fam in FAMILIES:
        for d in (2, 5, 8):
            a = [rng.random() for _ in range(d)]
            u = [rng.random() for _ in range(d)]
            h, e = OLD_DIFFICULTY[fam]
            scale = h / d ** e / sum(a)
            out.append({"name": f"{fam}_{d}", "family": fam, "d": d, "a": [x * scale for x in a],
                        "u": u})
    return out


def battery(label, dims=None, difficulty=None):
    """The battery a --battery entry names: OLD, or an integer seed."""
    return old_battery() if label == OLD else draw(int(label), dims, difficulty)


def _peak_mass(pk):
    """The weight of one normal peak that falls inside [0, 1]^d."""
    m = pk["weight"]
    for c, w in zip(pk["centre"], pk["width"]):
        s = w * math.sqrt(2)
        m *= (math.erf((1 - c) / s) + math.erf(c / s)) / 2
    return m


def exact(g):
    """Closed forms over [0, 1]^d."""
    fam, d = g["family"], g["d"]
    if fam in PEAK_FAMILIES:
        return sum(_peak_mass(pk) for pk in g["peaks"])
    a, u = g["a"], g["u"]
    if fam == "oscillatory":
        p = complex(math.cos(2 * math.pi * u[0]), math.sin(2 * math.pi * u[0]))
        for ai in a:
            p *= (complex(math.cos(ai), math.sin(ai)) - 1) / complex(0, ai)
        return p.real
    if fam == "product_peak":
        return math.prod(ai * (math.atan(ai * (1 - ui)) + math.atan(ai * ui))
                         for ai, ui in zip(a, u))
    if fam == "corner_peak":
        # Inclusion-exclusion over the cube's corners, in exact rationals (the
        # alternating sum cancels to a small part of its terms):
        # (1 / (d! prod a)) sum_S (-1)^|S| / (1 + sum_S a); 2^d terms.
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


def _lit(v):
    return repr(float(v))


def _power(n):
    """s^n as a product of repeated squares s, s2, s4, s8: (declarations,
    expression); multiplications vectorize where pow does not."""
    decls, sq, k = [], "s", 1
    terms = []
    while n:
        if n & 1:
            terms.append(sq)
        n >>= 1
        if n:
            nxt = f"s{2 * k}"
            decls.append(f"real {nxt} = {sq} * {sq};")
            sq, k = nxt, 2 * k
    return decls, " * ".join(reversed(terms))


def _peak_params(pk):
    """(norm, k): the peak's weight / prod(w sqrt(2 pi)) and 1 / (w sqrt 2)."""
    norm = pk["weight"] / math.prod(w * math.sqrt(2 * math.pi) for w in pk["width"])
    return norm, [1 / (w * math.sqrt(2)) for w in pk["width"]]


def opencl_body(g):
    """The integrand as an OpenCL C body over x[0..d-1], constants inlined."""
    fam, d = g["family"], g["d"]
    L = []
    if fam in PEAK_FAMILIES:
        L.append("real r = 0, s, t;")
        for pk in g["peaks"]:
            norm, k = _peak_params(pk)
            L.append("s = 0;")
            for i in range(d):
                L.append(f"t = (x[{i}] - {_lit(pk['centre'][i])}) * {_lit(k[i])}; s += t * t;")
            L.append(f"r += {_lit(norm)} * exp(-s);")
        L.append("return r;")
        return "\n  ".join(L)
    a, u = g["a"], g["u"]
    ax = " + ".join(f"{_lit(a[i])} * x[{i}]" for i in range(d))  # a.x
    if fam == "oscillatory":
        L.append("real s = " + ax + ";")
        L.append(f"return cos({_lit(2 * math.pi * u[0])} + s);")
    elif fam == "product_peak":
        L.append("real p = 1, t;")
        for i in range(d):
            L.append(f"t = x[{i}] - {_lit(u[i])}; p *= 1 / ({_lit(1 / a[i] ** 2)} + t * t);")
        L.append("return p;")
    elif fam == "corner_peak":
        L.append("real s = 1 + " + ax + ";")
        decls, expr = _power(d + 1)
        L.extend(decls)
        L.append(f"return 1 / ({expr});")
    elif fam == "gaussian":
        L.append("real s = 0, t;")
        for i in range(d):
            L.append(f"t = {_lit(a[i])} * (x[{i}] - {_lit(u[i])}); s += t * t;")
        L.append("return exp(-s);")
    elif fam == "continuous":
        L.append("real s = " + " + ".join(f"{_lit(a[i])} * fabs(x[{i}] - {_lit(u[i])})"
                                        for i in range(d)) + ";")
        L.append("return exp(-s);")
    else:
        L.append("real s = " + ax + ";")
        L.append(f"return (x[0] > {_lit(u[0])} || x[1] > {_lit(u[1])}) ? (real)0 : exp(s);")
    return "\n  ".join(L)


def strata_job(g, calls, extra_keys=""):
    """One [[job]] table of a strata config for g."""
    return (f'[[job]]\nname = "{g["name"]}"\ndims = {g["d"]}\n'
            f'exact = {exact(g)!r}\nsamples = {calls}\n{extra_keys}\n'
            f'integrand = """\n  {opencl_body(g)}\n"""\n\n')


def gsl_line(g):
    """g as a line of bench/genz_gsl's battery file."""
    head = [g["name"], g["family"], str(g["d"])]
    if g["family"] in PEAK_FAMILIES:
        body = [str(len(g["peaks"]))]
        for pk in g["peaks"]:
            body += [repr(v) for v in [pk["weight"]] + pk["centre"] + pk["width"]]
    else:
        body = [repr(v) for v in g["a"] + g["u"]]
    return " ".join(head + body) + "\n"


def numpy_f(g):
    """g as a batch function of an (n, d) numpy array, for the vegas package."""
    import numpy as np
    fam, d = g["family"], g["d"]
    if fam in PEAK_FAMILIES:
        ps = [(n, np.array(pk["centre"]), np.array(k))
              for pk in g["peaks"] for n, k in [_peak_params(pk)]]
        return lambda x: sum(n * np.exp(-np.sum(((x - c) * k) ** 2, axis=1)) for n, c, k in ps)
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
