#!/usr/bin/env bash
# bench/isolation_overhead.sh -- what running jobs in a worker process costs.
#
# Usage: bench/isolation_overhead.sh [BUILD_DIR] [REPEATS] [JOBS]   (defaults: build, 7, 200)
#
# Writes a config of JOBS tiny jobs (2-d, 1e4 samples each, each with its own
# name and parameter value) and times whole `strata run` processes on it,
# isolated (the default: a supervisor and a worker process) and with
# --no-isolation, alternating, after one run to fill the program cache. It
# prints the wall and CPU (user + system, both processes) medians, what
# isolation adds to the whole process, and that per job:
# (T_isolated - T_in_process) / JOBS; and the same from the fastest runs.
set -euo pipefail

script_dir=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)
build=${1:-$script_dir/../build}
repeats=${2:-7}
jobs=${3:-200}
strata="$build/strata"
[[ -x $strata ]] || { echo "isolation_overhead.sh: no $strata; build first" >&2; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export STRATA_CACHE_DIR="$tmp/cache"

python3 - "$tmp" "$jobs" <<'PY'
import sys
tmp, n = sys.argv[1], int(sys.argv[2])
open(f"{tmp}/batch.toml", "w").write("".join(
    f'[[job]]\nname = "tiny-{i}"\ndims = 2\nintegrand = "a * x[0] * x[1]"\n'
    f'params = {{ a = {1 + 0.01 * i} }}\nsamples = 1e4\n\n' for i in range(n)))
PY

python3 - "$strata" "$tmp" "$jobs" "$repeats" <<'PY'
import os, resource, statistics, subprocess, sys, time
strata, tmp, n, repeats = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])

def run(extra):
    """Wall and CPU (user + system, all processes) seconds of one whole run."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([strata, "run", f"{tmp}/batch.toml", "--quiet", "--out", f"{tmp}/out", *extra],
                   check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu

run([])  # fills the program cache
iso, inproc = [], []
for _ in range(repeats):  # alternating, so that the machine's load falls on both alike
    iso.append(run([]))
    inproc.append(run(["--no-isolation"]))
for name, runs in (("isolated", iso), ("in-process", inproc)):
    print(f"{name:10} wall: " + " ".join(f"{w:.3f}" for w, _ in runs))
med = lambda runs, k: statistics.median(r[k] for r in runs)
for what, k in (("wall", 0), ("cpu", 1)):
    ti, tp = med(iso, k), med(inproc, k)
    print(f"{n} jobs, warm, {what} median: isolated {ti:.3f} s, in-process {tp:.3f} s; "
          f"isolation adds {ti - tp:+.3f} s, {(ti - tp) / n * 1e3:+.3f} ms per job")
ti, tp = min(w for w, _ in iso), min(w for w, _ in inproc)
print(f"{n} jobs, warm, wall minimum: isolated {ti:.3f} s, in-process {tp:.3f} s; "
      f"{(ti - tp) / n * 1e3:+.3f} ms per job")
PY
