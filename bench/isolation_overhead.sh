#!/usr/bin/env bash
# bench/isolation_overhead.sh -- what running jobs in a worker process costs.
#
# Usage: bench/isolation_overhead.sh [BUILD_DIR] [REPEATS] [JOBS]   (defaults: build, 7, 200)
#
# Writes a config of JOBS tiny jobs (2-d, 1e4 samples each, each with its own
# name and parameter value) and times whole `strata run` processes on it,
# isolated (the default: a supervisor and a worker process) and with
# --no-isolation, alternating, after one run to fill the program cache. It
# prints both medians, what isolation adds to the whole process, and that
# per job: (T_isolated - T_in_process) / JOBS.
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

wall() {  # seconds of one whole run
  local t0 t1
  t0=$(date +%s.%N)
  "$strata" run "$tmp/batch.toml" --quiet --out "$tmp/out" "$@"
  t1=$(date +%s.%N)
  python3 -c "print($t1 - $t0)"
}
median() { python3 -c "import statistics,sys; print(statistics.median(map(float, sys.argv[1:])))" "$@"; }

wall >/dev/null  # fills the program cache
iso=() inproc=()
for ((r = 0; r < repeats; ++r)); do
  iso+=("$(wall)")
  inproc+=("$(wall --no-isolation)")
done
echo "isolated runs:   ${iso[*]}"
echo "in-process runs: ${inproc[*]}"
python3 - "$jobs" "$(median "${iso[@]}")" "$(median "${inproc[@]}")" <<'PY'
import sys
n, ti, tp = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
print(f"{n} jobs, warm: isolated median {ti:.3f} s, in-process median {tp:.3f} s whole process")
print(f"isolation adds {ti - tp:+.3f} s to the process, {(ti - tp) / n * 1e3:+.3f} ms per job")
PY
