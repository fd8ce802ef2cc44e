#!/usr/bin/env python3
"""bench/render/bench.py -- strata's render against Mitsuba 3 on the Cornell box.

Run it through bench/render/run.sh, which sets up Mitsuba and LLVM; README.md
beside this file says what it measures and what its options do.
"""
import argparse
import hashlib
import json
import math
import os
import platform
import pprint
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import drjit as dr
import mitsuba as mi
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BASELINE = "llvm_ad_rgb"  # the renderer every ratio is taken against
WARMUP_SPP = 4
REF_SEED_BASE = 1_000_000  # reference seeds never meet the benchmark's (1, 2, ...)


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def parse_list(text, kind=str):
    items = [kind(v) for v in text.split(",") if v.strip()]
    if not items:
        raise argparse.ArgumentTypeError(f"empty list '{text}'")
    return items


def args_parser():
    p = argparse.ArgumentParser(prog="bench/render/run.sh", description=(
        "strata's render against Mitsuba 3 (mi.cornell_box(), path tracer, box filter, 256x256)"))
    p.add_argument("--spp-list", type=lambda s: parse_list(s, int), default=[16, 64, 256],
                   help="samples per pixel to time and measure (default 16,64,256)")
    p.add_argument("--repeats", type=int, default=3, help="timed runs per point; the median is kept (3)")
    p.add_argument("--seeds", type=int, default=5, help="seeds whose RMSEs are averaged per point (5)")
    p.add_argument("--quick", action="store_true",
                   help="smoke run: spp 4,16, 1 repeat, 2 seeds; a small reference if no full one is there")
    p.add_argument("--variants", type=lambda s: parse_list(s), default=["llvm_ad_rgb", "scalar_rgb"],
                   help="Mitsuba variants (default llvm_ad_rgb,scalar_rgb)")
    p.add_argument("--strata", default=os.path.join(ROOT, "build", "strata"),
                   help="strata's command line (split like a shell would; default build/strata)")
    p.add_argument("--no-strata", action="store_true", help="Mitsuba only")
    p.add_argument("--config", default=os.path.join(ROOT, "configs", "cornell.toml"),
                   help="strata's config (default configs/cornell.toml)")
    p.add_argument("--job", default="cornell", help="the render job's name: DIR/<job>.exr (cornell)")
    p.add_argument("--samplers", type=lambda s: parse_list(s), default=["independent", "stratified", "sobol"],
                   help="strata's samplers (default independent,stratified,sobol)")
    p.add_argument("--ref-seeds", type=int, default=32, help="reference: independent renders (32)")
    p.add_argument("--ref-spp", type=int, default=256, help="reference: spp of each (256)")
    p.add_argument("--fresh-reference", action="store_true", help="render the reference anew")
    p.add_argument("--target-rmse", type=float, default=None,
                   help="the RMSE that time-to-RMSE is for (default: llvm_ad_rgb's at the largest spp)")
    p.add_argument("--cache", default=os.environ.get("STRATA_BENCH_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "strata-bench"),
        help="where the reference is kept (default ${XDG_CACHE_HOME:-~/.cache}/strata-bench)")
    p.add_argument("--json", default=None, help="write the results to this file")
    p.add_argument("--dict-out", default=os.path.join(HERE, "mitsuba_cornell_box.txt"),
                   help="where the printed mi.cornell_box() dict is saved ('' for nowhere)")
    return p


# --- the scene ----------------------------------------------------------------------------------

def scene_dict():
    d = mi.cornell_box()
    d["sensor"]["film"]["rfilter"] = {"type": "box"}
    d["integrator"] = {"type": "path", "max_depth": 8}
    d["sensor"]["sampler"] = {"type": "independent", "sample_count": 16}
    return d


def scene_hash():
    return hashlib.sha256(pprint.pformat(scene_dict()).encode()).hexdigest()[:16]


def show_dict(path):
    text = pprint.pformat(mi.cornell_box(), width=100)
    header = (f"# mi.cornell_box() of Mitsuba {mi.__version__}, as pprint prints it "
              f"(variant {mi.variant()}).\n"
              "# bench/render renders it with sensor.film.rfilter replaced by {'type': 'box'}.\n")
    print(header + text, flush=True)
    if path:
        with open(path, "w") as f:
            f.write(header + text + "\n")


def image_axes(scene):
    """Which world directions Mitsuba's image columns and rows run along, from camera rays."""
    sensor = scene.sensors()[0]

    def direction(u, v):
        ray, _ = sensor.sample_ray(0.0, 0.5, [u, v], [0.5, 0.5])
        return np.array([float(ray.d[0]), float(ray.d[1]), float(ray.d[2])])

    def name(vec):
        i = int(np.argmax(np.abs(vec)))
        return ("+" if vec[i] > 0 else "-") + "xyz"[i]

    return name(direction(0.9, 0.5) - direction(0.1, 0.5)), name(direction(0.5, 0.9) - direction(0.5, 0.1))


# --- images ---------------------------------------------------------------------------------------

def read_rgb(path):
    b = mi.Bitmap(path)
    a = np.array(b).astype(np.float64)
    if a.ndim == 2:
        a = a[..., None]
    names = [f.name for f in b.struct_()]
    if all(c in names for c in "RGB"):
        a = a[..., [names.index(c) for c in "RGB"]]
    elif a.shape[-1] >= 3:
        a = a[..., :3]
    else:
        raise ValueError(f"{path}: {a.shape[-1]} channel(s), need RGB")
    return a


def write_rgb(path, a):
    mi.Bitmap(np.ascontiguousarray(a, dtype=np.float32)).write(path)


def rmse(img, ref):
    return float(np.sqrt(np.mean((img - ref) ** 2)))


# --- renderers ------------------------------------------------------------------------------------

class Mitsuba:
    kind = "mitsuba"
    sampler = "independent"

    def __init__(self, variant):
        self.name = variant
        mi.set_variant(variant)
        mi.set_log_level(mi.LogLevel.Warn)
        self.scene = mi.load_dict(scene_dict())

    def render(self, spp, seed):
        mi.set_variant(self.name)
        if self.name.startswith(("llvm", "cuda")):
            dr.sync_thread()
        t0 = time.perf_counter()
        img = np.array(mi.render(self.scene, spp=spp, seed=seed))  # np.array waits for the kernels
        seconds = time.perf_counter() - t0
        return img[..., :3].astype(np.float64), None, seconds, {}


class Strata:
    kind = "strata"

    def __init__(self, cmd, config, sampler, job, tmp):
        self.cmd, self.config, self.sampler, self.job = cmd, config, sampler, job
        self.name = f"strata {sampler}"
        self.tmp = tmp

    def render(self, spp, seed):
        out = tempfile.mkdtemp(prefix=f"{self.sampler}-{spp}-{seed}-", dir=self.tmp)
        cmd = self.cmd + ["run", self.config, "--spp", str(spp), "--sampler", self.sampler,
                          "--seed", str(seed), "--out", out]
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"{shlex.join(cmd)} exited {r.returncode}:\n{r.stdout}")
        base = os.path.join(out, self.job)
        try:
            with open(base + ".json") as f:
                info = json.load(f)
            img, var = read_rgb(base + ".exr"), read_rgb(base + ".variance.exr")
        except (OSError, ValueError, RuntimeError) as e:
            raise RuntimeError(f"{shlex.join(cmd)}: its output in {out} is not what was expected: {e}")
        if "seconds" not in info:
            raise RuntimeError(f"{base}.json has no \"seconds\"")
        if int(info.get("spp", spp)) != spp:
            raise RuntimeError(f"{base}.json says spp {info['spp']}, asked for {spp}")
        shutil.rmtree(out, ignore_errors=True)
        return img, var, float(info["seconds"]), info


# --- the reference --------------------------------------------------------------------------------

def reference(args):
    """Mean of args.ref_seeds renders at args.ref_spp (llvm_ad_rgb) and the variance of that mean."""
    n, spp = args.ref_seeds, args.ref_spp
    stem = os.path.join(args.cache, "reference", f"cornell-{BASELINE}-{n}x{spp}")
    meta = {"renderer": f"Mitsuba {mi.__version__} {BASELINE}", "scene": scene_hash(),
            "seeds": n, "spp_per_seed": spp, "total_spp": n * spp, "seed_base": REF_SEED_BASE}
    paths = {"mean": stem + ".exr", "variance": stem + ".variance.exr", "meta": stem + ".json"}
    if not args.fresh_reference and all(os.path.exists(p) for p in paths.values()):
        with open(paths["meta"]) as f:
            old = json.load(f)
        if {k: old.get(k) for k in meta} == meta:
            log(f"reference: reusing {paths['mean']} ({n} x {spp} spp)")
            return read_rgb(paths["mean"]), read_rgb(paths["variance"]), dict(old, **paths)
        log(f"reference: {paths['meta']} is for another scene or Mitsuba; rendering it anew")
    if n < 2:
        sys.exit("bench.py: --ref-seeds must be at least 2 (the variance comes from the spread)")
    log(f"reference: {n} renders x {spp} spp with {BASELINE} into {stem}.* ...")
    r = Mitsuba(BASELINE)
    r.render(WARMUP_SPP, 0)
    mean = m2 = None
    t0 = time.perf_counter()
    for i in range(n):  # Welford's running mean and sum of squared deviations, in float64
        img, _, seconds, _ = r.render(spp, REF_SEED_BASE + i)
        if mean is None:
            mean, m2 = np.zeros_like(img), np.zeros_like(img)
        delta = img - mean
        mean += delta / (i + 1)
        m2 += delta * (img - mean)
        log(f"  reference render {i + 1}/{n}: {seconds:.1f} s")
    var_mean = m2 / (n - 1) / n
    meta["seconds"] = time.perf_counter() - t0
    os.makedirs(os.path.dirname(stem), exist_ok=True)
    write_rgb(paths["mean"], mean)
    write_rgb(paths["variance"], var_mean)
    with open(paths["meta"], "w") as f:
        json.dump(meta, f, indent=2)
    log(f"reference: done in {meta['seconds']:.0f} s")
    return read_rgb(paths["mean"]), read_rgb(paths["variance"]), dict(meta, **paths)


# --- statistics -----------------------------------------------------------------------------------

def fit(spp_list, seconds, rmses):
    """seconds per spp (least squares through 0), RMSE*sqrt(spp) (geometric mean) and the log-log slope."""
    s = np.array(spp_list, dtype=float)
    t = np.array(seconds, dtype=float)
    e = np.array(rmses, dtype=float)
    sec_per_spp = float(np.sum(t * s) / np.sum(s * s))
    c = float(np.exp(np.mean(np.log(e) + 0.5 * np.log(s))))
    slope = float(np.polyfit(np.log(s), np.log(e), 1)[0]) if len(s) > 1 else float("nan")
    return sec_per_spp, c, slope


def agreement(runs, ref, ref_var):
    """The per-pixel z test of strata's images (with their variances) against the reference."""
    zs, skipped = [], 0
    mean_sum, var_sum = np.zeros_like(ref), np.zeros_like(ref)
    for img, var in runs:
        if img.shape != ref.shape:
            raise RuntimeError(f"strata's image is {img.shape}, the reference {ref.shape}")
        diff = img - ref
        den = np.sqrt(np.maximum(var, 0) + ref_var)
        # Where neither image has any variance (black outside the box, the light seen directly),
        # equal values carry no information and unequal ones are outliers.
        exact = den == 0
        same = exact & (np.abs(diff) <= 1e-6 * np.maximum(1.0, np.abs(ref)))
        skipped += int(np.count_nonzero(same))
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(exact, np.inf, diff / np.where(exact, 1, den))
        zs.append(z[~same])
        mean_sum += img
        var_sum += np.maximum(var, 0)
    z = np.abs(np.concatenate(zs))
    k = len(runs)
    # The image mean of the runs' average against the reference's, in standard errors.
    npix = ref.size
    d = float(np.mean(mean_sum / k) - np.mean(ref))
    se = float(np.sqrt(np.sum(var_sum) / k ** 2 + np.sum(ref_var)) / npix)
    finite = z[np.isfinite(z)]
    return {"images": k, "values": int(z.size), "skipped_exact": skipped,
            "frac_abs_z_gt_4": float(np.mean(z > 4)), "frac_abs_z_gt_3": float(np.mean(z > 3)),
            "mean_z2": float(np.mean(finite ** 2)) if finite.size else float("nan"),
            "max_abs_z": float(np.max(z)) if z.size else float("nan"),
            "mean_diff": d, "mean_diff_rel": d / float(np.mean(ref)), "mean_diff_se": se,
            "mean_diff_z": d / se if se > 0 else float("nan")}


# --- main -----------------------------------------------------------------------------------------

def main():
    args = args_parser().parse_args()
    if args.quick:
        args.spp_list, args.repeats, args.seeds = [4, 16], 1, 2
    if args.repeats < 1 or args.seeds < 1 or min(args.spp_list) < 1:
        sys.exit("bench.py: --repeats, --seeds and every spp must be at least 1")
    if BASELINE not in args.variants:
        args.variants.insert(0, BASELINE)
    spp_list = sorted(set(args.spp_list))
    top = spp_list[-1]

    mi.set_variant("scalar_rgb")
    show_dict(args.dict_out)
    col, row = image_axes(mi.load_dict(scene_dict()))
    print(f"\nMitsuba's image axes for this camera: column index grows along world {col}, "
          f"row index along world {row} (row 0 is the top).\n", flush=True)

    if args.quick and not args.fresh_reference:
        full = os.path.join(args.cache, "reference",
                            f"cornell-{BASELINE}-{args.ref_seeds}x{args.ref_spp}.json")
        if not os.path.exists(full):
            args.ref_seeds, args.ref_spp = 4, 64
            log("--quick: no full reference yet, so a small one (4 x 64 spp) stands in")
    ref, ref_var, ref_meta = reference(args)
    noise_floor = float(np.sqrt(np.mean(ref_var)))

    tmp = tempfile.mkdtemp(prefix="strata-render-bench-")
    try:
        renderers = [Mitsuba(v) for v in args.variants]
        if not args.no_strata:
            cmd = shlex.split(args.strata)
            renderers += [Strata(cmd, args.config, s, args.job, tmp) for s in args.samplers]
        for r in renderers:  # warm-up: JIT compiles, kernel builds, caches
            log(f"warm-up: {r.name} at {WARMUP_SPP} spp")
            r.render(WARMUP_SPP, 0)

        runs = max(args.repeats, args.seeds)
        res = {r.name: {s: {"seconds": [], "rmse": []} for s in spp_list} for r in renderers}
        z_runs = {r.name: [] for r in renderers if r.kind == "strata"}
        for spp in spp_list:
            for i in range(runs):
                k = i % len(renderers)  # alternate, and rotate who goes first
                for r in renderers[k:] + renderers[:k]:
                    seed = i + 1
                    img, var, seconds, _ = r.render(spp, seed)
                    point = res[r.name][spp]
                    if i < args.repeats:
                        point["seconds"].append(seconds)
                    if i < args.seeds:
                        point["rmse"].append(rmse(img, ref))
                        if spp == top and r.kind == "strata":
                            z_runs[r.name].append((img, var))
                    log(f"{r.name:22} spp {spp:5} seed {seed}: {seconds:8.3f} s, "
                        f"rmse {rmse(img, ref):.5f}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    npix = ref.shape[0] * ref.shape[1]
    rows = []
    for r in renderers:
        row = {"name": r.name, "kind": r.kind, "sampler": r.sampler, "spp": {}}
        for spp in spp_list:
            p = res[r.name][spp]
            sec = statistics.median(p["seconds"])
            row["spp"][str(spp)] = {"seconds_median": sec, "seconds": p["seconds"],
                                    "paths_per_second": npix * spp / sec,
                                    "rmse_mean": float(np.mean(p["rmse"])), "rmse": p["rmse"]}
        pts = [row["spp"][str(s)] for s in spp_list]
        sps, c, slope = fit(spp_list, [p["seconds_median"] for p in pts], [p["rmse_mean"] for p in pts])
        row.update(seconds_per_spp=sps, rmse_sqrt_spp=c, rmse_slope=slope)
        if r.name in z_runs:
            row["agreement"] = agreement(z_runs[r.name], ref, ref_var)
            row["agreement"]["spp"] = top
        rows.append(row)
    base = next(row for row in rows if row["name"] == BASELINE)
    target = args.target_rmse or base["spp"][str(top)]["rmse_mean"]
    for row in rows:
        row["time_to_target"] = row["seconds_per_spp"] * (row["rmse_sqrt_spp"] / target) ** 2
    for row in rows:
        row["time_ratio_vs_llvm"] = row["time_to_target"] / base["time_to_target"]

    print(f"\nCornell box 256x256, path max_depth 8, box filter; reference {ref_meta['total_spp']} spp "
          f"({ref_meta['seeds']} x {ref_meta['spp_per_seed']}, {BASELINE}), its own noise "
          f"{noise_floor:.2e} RMS.")
    print(f"Times: median of {args.repeats} warm runs; RMSE: mean of {args.seeds} seeds; "
          f"t(rmse): seconds to reach RMSE {target:.5f} with RMSE ~ spp^-1/2.")
    head = (f"{'renderer':20}" + "".join(f"{'Mpath/s@' + str(s):>13}" for s in spp_list)
            + "".join(f"{'rmse@' + str(s):>11}" for s in spp_list)
            + f"{'slope':>7}{'t(rmse) s':>11}{'t/llvm':>8}")
    print(head)
    print("-" * len(head))
    for row in rows:
        print(f"{row['name']:20}"
              + "".join(f"{row['spp'][str(s)]['paths_per_second'] / 1e6:13.3f}" for s in spp_list)
              + "".join(f"{row['spp'][str(s)]['rmse_mean']:11.5f}" for s in spp_list)
              + f"{row['rmse_slope']:7.2f}{row['time_to_target']:11.3f}{row['time_ratio_vs_llvm']:8.2f}")
    for row in rows:
        a = row.get("agreement")
        if a:
            print(f"\n{row['name']} against the reference, {a['images']} image(s) at {a['spp']} spp, "
                  f"{a['values']} pixel values ({a['skipped_exact']} equal and exact, left out):\n"
                  f"  |z| > 4: {a['frac_abs_z_gt_4']:.2e} (normal: 6.3e-05)   "
                  f"|z| > 3: {a['frac_abs_z_gt_3']:.2e} (normal: 2.7e-03)   "
                  f"mean z^2: {a['mean_z2']:.3f} (1 if the variances are right)   max |z|: {a['max_abs_z']:.1f}\n"
                  f"  image mean: {a['mean_diff']:+.3e} ({100 * a['mean_diff_rel']:+.3f}%) = "
                  f"{a['mean_diff_z']:+.2f} standard errors")

    if args.json:
        out = {"scene": "mi.cornell_box() with a box filter, 256x256, path max_depth 8",
               "mitsuba": mi.__version__, "drjit": dr.__version__,
               "machine": {"cpus": os.cpu_count(), "platform": platform.platform(),
                           "processor": platform.processor()},
               "strata": None if args.no_strata else args.strata,
               "repeats": args.repeats, "seeds": args.seeds, "spp_list": spp_list,
               "reference": dict(ref_meta, noise_rms=noise_floor),
               "target_rmse": target, "renderers": rows}
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)
        log(f"wrote {args.json}")


if __name__ == "__main__":
    main()
