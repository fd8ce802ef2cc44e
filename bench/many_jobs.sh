#!/usr/bin/env bash
# bench/many_jobs.sh -- what a job costs beyond its sampling, in a batch.
#
# Usage: bench/many_jobs.sh [BUILD_DIR] [REPEATS] [JOBS]   (defaults: build, 5, 100)
#
# Writes a config of JOBS small jobs (4-d Gaussians, 1e5 samples each, each
# with its own name and parameter value, as a parameter study would have) and
# a config holding only the first of them. With a fresh program cache it
# times the first (cold) run of the batch, then REPEATS warm runs of each
# config, interleaved. The per-job overhead is
#     ((T_batch - S_batch) - (T_one - S_one)) / (JOBS - 1)
# with T the median whole-process wall time and S the sampling seconds the
# result files report: the process's fixed start-up cost cancels out.
set -euo pipefail

script_dir=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)
build=${1:-$script_dir/../build}
repeats=${2:-5}
jobs=${3:-100}
strata="$build/strata"
[[ -x $strata ]] || { echo "many_jobs.sh: no $strata; build first" >&2; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export STRATA_CACHE_DIR="$tmp/cache"

python3 - "$tmp" "$jobs" <<'PY'
import sys
tmp, n = sys.argv[1], int(sys.argv[2])
def job(i):
    return (f'[[job]]\nname = "study-{i}"\ndims = 4\n'
            f'integrand = "exp(-a * (x[0]*x[0] + x[1]*x[1] + x[2]*x[2] + x[3]*x[3]))"\n'
            f'params = {{ a = {1 + 0.01 * i} }}\nsamples = 1e5\n\n')
open(f"{tmp}/batch.toml", "w").write("".join(job(i) for i in range(n)))
open(f"{tmp}/one.toml", "w").write(job(0))
PY

wall() {  # seconds of one whole run
  local t0 t1
  t0=$(date +%s.%N)
  "$strata" run "$1" --quiet --out "$2"
  t1=$(date +%s.%N)
  python3 -c "print($t1 - $t0)"
}
sampling() {  # sum of the results' sampling seconds
  python3 -c "import json,glob,sys; print(sum(json.load(open(f))['seconds'] for f in glob.glob(sys.argv[1] + '/*.json')))" "$1"
}
median() { python3 -c "import statistics,sys; print(statistics.median(map(float, sys.argv[1:])))" "$@"; }

cold=$(wall "$tmp/batch.toml" "$tmp/out-cold")
batch=() one=()
for ((r = 0; r < repeats; ++r)); do
  batch+=("$(wall "$tmp/batch.toml" "$tmp/out-batch")")
  one+=("$(wall "$tmp/one.toml" "$tmp/out-one")")
done
tb=$(median "${batch[@]}") to=$(median "${one[@]}")
sb=$(sampling "$tmp/out-batch") so=$(sampling "$tmp/out-one")
python3 - "$jobs" "$cold" "$tb" "$sb" "$to" "$so" <<'PY'
import sys
n, cold, tb, sb, to, so = int(sys.argv[1]), *map(float, sys.argv[2:])
print(f"batch of {n} jobs: cold run {cold:.3f} s (program cache empty)")
print(f"batch of {n} jobs: warm median {tb:.3f} s whole process, {sb:.3f} s of it sampling")
print(f"one job:          warm median {to:.3f} s whole process, {so:.4f} s of it sampling")
print(f"per-job overhead beyond sampling: {((tb - sb) - (to - so)) / (n - 1) * 1e3:.2f} ms")
PY
