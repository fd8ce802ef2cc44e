#!/usr/bin/env bash
# bench/startup.sh -- what a strata process costs before and after its work:
# two strata executables side by side, whole-process wall time.
#
# Usage: bench/startup.sh STRATA_A STRATA_B [RUNS]   (RUNS default 21)
#
# Times, for each executable, `strata --version` and `strata run` of a small
# 2-d integrate job (a Gaussian, 3e5 samples) with its program cache warm
# (one untimed run of each first), RUNS times each, the four commands
# interleaved A, B, A, B so that the machine's noise falls on both alike;
# prints the medians and the ratios A / B. Each executable finds its own
# image module (beside it, or its build directory) as it always does.
set -euo pipefail
a=${1:?usage: bench/startup.sh STRATA_A STRATA_B [RUNS]}
b=${2:?usage: bench/startup.sh STRATA_A STRATA_B [RUNS]}
runs=${3:-21}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export STRATA_CACHE_DIR="$tmp/cache"
cat > "$tmp/small.toml" <<'TOML'
[[job]]
name = "gauss-2d"
dims = 2
integrand = "exp(-(x[0]*x[0] + x[1]*x[1]))"
samples = 3e5
TOML
for s in "$a" "$b"; do "$s" run "$tmp/small.toml" --quiet --out "$tmp/out"; done

python3 - "$a" "$b" "$runs" "$tmp" <<'PY'
import statistics, subprocess, sys, time
a, b, runs, tmp = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
commands = {
    "--version": ["--version"],
    "run (2-d, 3e5 samples, warm cache)": ["run", f"{tmp}/small.toml", "--quiet", "--out", f"{tmp}/out"],
}
times = {(c, s): [] for c in commands for s in (a, b)}
for _ in range(runs):
    for c, args in commands.items():
        for s in (a, b):
            t0 = time.perf_counter()
            subprocess.run([s, *args], check=True, stdout=subprocess.DEVNULL)
            times[(c, s)].append(time.perf_counter() - t0)
print(f"A = {a}\nB = {b}\n{runs} runs each, interleaved; medians (min-max)")
for c in commands:
    ma, mb = (statistics.median(times[(c, s)]) for s in (a, b))
    span = lambda s: f"{min(times[(c, s)]):.3f}-{max(times[(c, s)]):.3f}"
    print(f"  {c}: A {ma:.3f} s ({span(a)}), B {mb:.3f} s ({span(b)}), A/B {ma / mb:.1f}")
PY
