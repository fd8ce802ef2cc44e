#!/usr/bin/env python3
"""bench/render/fake_strata.py -- a stand-in for `strata run` on the Cornell box.

Usage: fake_strata.py run CONFIG --spp N --sampler S --seed K --out DIR [--quiet]

Writes what bench.py expects of strata's render job: DIR/<stem>.exr (mean
radiance, float RGB), DIR/<stem>.variance.exr (per-pixel variance of that
mean) and DIR/<stem>.json ("seconds", "paths_per_second", "spp"), where <stem>
is CONFIG's file name without .toml. CONFIG is not read: the image is
Mitsuba's own (llvm_ad_rgb, mi.cornell_box() with a box filter, path tracer at
max_depth 8), made by a sample loop of its own so that the variance comes from
each pixel's samples, as a renderer would report it. Samplers: independent,
stratified, sobol (Mitsuba's ldsampler).

So `bench/render/run.sh --strata bench/render/fake_strata.py` tests the
benchmark's strata side, and shows what its agreement test gives for an
unbiased renderer (independent). Mitsuba's ldsampler, though, is about 0.4%
dark on this scene at 256 spp (in mi.render too), so the fake's sobol row is a
biased one that the test should flag.
FAKE_STRATA_SCALE=1.01 in the environment scales the image by 1.01, a bias the
agreement test should catch. Needs the benchmark's virtualenv (run.sh puts it
first on PATH).
"""
import argparse
import json
import os
import sys
import time

import drjit as dr
import mitsuba as mi
import numpy as np

MITSUBA_SAMPLER = {"independent": "independent", "stratified": "stratified", "sobol": "ldsampler"}


def main():
    p = argparse.ArgumentParser(prog="fake_strata.py")
    p.add_argument("command", choices=["run"])
    p.add_argument("config")
    p.add_argument("--spp", type=int, required=True)
    p.add_argument("--sampler", default="independent", choices=sorted(MITSUBA_SAMPLER))
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", required=True)
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args()
    if a.spp < 2:
        sys.exit("fake_strata.py: --spp must be at least 2 (a variance needs two samples)")

    mi.set_variant("llvm_ad_rgb")
    mi.set_log_level(mi.LogLevel.Warn)
    d = mi.cornell_box()
    d["sensor"]["film"]["rfilter"] = {"type": "box"}
    scene = mi.load_dict(d)
    sensor = scene.sensors()[0]
    integrator = scene.integrator()
    w, h = (int(v) for v in sensor.film().size())
    spp = a.spp
    n = w * h * spp

    t0 = time.perf_counter()
    sampler = mi.load_dict({"type": MITSUBA_SAMPLER[a.sampler], "sample_count": spp})
    sampler.set_samples_per_wavefront(spp)
    sampler.seed(a.seed, n)
    pix = dr.arange(mi.UInt32, n) // spp  # a pixel's samples are consecutive lanes
    pos = mi.Vector2f(mi.Float(pix % w), mi.Float(pix // w)) + sampler.next_2d()
    ray, weight = sensor.sample_ray_differential(
        0.0, sampler.next_1d(), pos * mi.Vector2f(1.0 / w, 1.0 / h), sampler.next_2d())
    radiance, _, _ = integrator.sample(scene, sampler, ray)
    radiance = radiance * weight
    s1 = [dr.block_sum(radiance[c], spp) for c in range(3)]
    s2 = [dr.block_sum(dr.square(radiance[c]), spp) for c in range(3)]
    dr.eval(s1, s2)
    dr.sync_thread()  # the LLVM backend launches asynchronously
    seconds = time.perf_counter() - t0

    s1 = np.stack([np.array(v, dtype=np.float64) for v in s1], axis=-1).reshape(h, w, 3)
    s2 = np.stack([np.array(v, dtype=np.float64) for v in s2], axis=-1).reshape(h, w, 3)
    mean = s1 / spp
    var_mean = np.maximum(s2 / spp - mean * mean, 0.0) / (spp - 1)
    scale = float(os.environ.get("FAKE_STRATA_SCALE", "1"))
    mean *= scale
    var_mean *= scale * scale

    os.makedirs(a.out, exist_ok=True)
    stem = os.path.splitext(os.path.basename(a.config))[0]
    mi.Bitmap(mean.astype(np.float32)).write(os.path.join(a.out, stem + ".exr"))
    mi.Bitmap(var_mean.astype(np.float32)).write(os.path.join(a.out, stem + ".variance.exr"))
    info = {"name": stem, "fake": True, "sampler": a.sampler, "seed": a.seed, "spp": spp,
            "width": w, "height": h, "seconds": seconds, "paths_per_second": n / seconds}
    with open(os.path.join(a.out, stem + ".json"), "w") as f:
        json.dump(info, f, indent=2)
    if not a.quiet:
        print(f"fake strata: {stem} {a.sampler} spp {spp} seed {a.seed}: {seconds:.3f} s")


if __name__ == "__main__":
    main()
