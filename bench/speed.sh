#!/usr/bin/env bash
# bench/speed.sh -- whole-process speed of strata against the native reference.
#
# Usage: bench/speed.sh [BUILD_DIR] [REPEATS]      (defaults: build, 5)
#
# Runs REPEATS times each, interleaved:
#   (a) BUILD/bench/reference_gauss 1073741824 1
#   (b) BUILD/strata run bench/gauss8d.toml --out TMPDIR --quiet
# and reports the median whole-process wall time and samples/s of each, and
# the ratio strata/reference of the median samples/s.
#
# Whole-process time is what a user waits for, so it includes strata's
# start-up, config parsing and OpenCL/PoCL set-up, and the reference's thread
# start-up.  One untimed warm-up run of each comes first, so strata's PoCL
# kernel cache is warm (and both binaries and their libraries are in the page
# cache); the timed numbers are therefore steady-state, not first-run.
# Runs are interleaved, and the order within each pair alternates, so slow
# drift in the machine (thermal, noisy neighbours) hits both sides alike.
#
# A relative BUILD_DIR is taken relative to the current directory; the
# default is <repo>/build.  Exits non-zero if any command fails.

set -euo pipefail

die() {
    echo "speed.sh: $*" >&2
    exit 1
}

script_dir=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)
root=$(cd -- "$script_dir/.." && pwd)

build=${1:-$root/build}
repeats=${2:-5}
[[ $# -le 2 ]] || die "usage: bench/speed.sh [BUILD_DIR] [REPEATS]"
[[ $repeats =~ ^[1-9][0-9]*$ ]] || die "REPEATS must be a positive integer, got '$repeats'"
[[ -d $build ]] || die "build directory '$build' not found"
build=$(cd -- "$build" && pwd)

samples=1073741824 # must match bench/gauss8d.toml
seed=1
config=$root/bench/gauss8d.toml
job=bench-gauss-8d # [[job]] name in the config -> DIR/<name>.json
ref=$build/bench/reference_gauss
strata=$build/strata

[[ -x $ref ]] || die "'$ref' not found or not executable (build the bench/ target first)"
[[ -x $strata ]] || die "'$strata' not found or not executable"
[[ -f $config ]] || die "config '$config' not found"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/strata-speed.XXXXXX")
trap 'rm -rf -- "$tmp"' EXIT

# Wall clock in seconds with sub-millisecond resolution.  Bash 5's
# EPOCHREALTIME avoids forking date(1) inside the timed region.
now() {
    if [[ -n ${EPOCHREALTIME:-} ]]; then
        echo "${EPOCHREALTIME/,/.}" # some locales use a decimal comma
    else
        date +%s.%N
    fi
}

# Median of the arguments (mean of the middle two for an even count).
median() {
    printf '%s\n' "$@" | sort -g | awk '
        { v[NR] = $1 }
        END {
            if (NR % 2) printf "%.6f\n", v[(NR + 1) / 2]
            else        printf "%.6f\n", (v[NR / 2] + v[NR / 2 + 1]) / 2
        }'
}

# Pull "estimate" out of a JSON text, best effort (for the report only).
estimate_of() {
    grep -o '"estimate"[[:space:]]*:[[:space:]]*[-+0-9.eE]*' <<<"$1" | head -n1 |
        sed 's/.*:[[:space:]]*//' || true
}

ref_out="" # last reference stdout
run_ref() {
    ref_out=$("$ref" "$samples" "$seed") || die "reference_gauss failed (exit $?)"
    [[ $ref_out == *'"samples_per_second"'* ]] || die "reference_gauss printed no result: $ref_out"
}

strata_json="" # last strata result file contents
run_strata() {
    rm -f -- "$tmp/$job.json"
    (cd -- "$root" && "$strata" run "$config" --out "$tmp" --quiet) ||
        die "strata run failed (exit $?)"
    [[ -s $tmp/$job.json ]] || die "strata wrote no $tmp/$job.json"
    strata_json=$(<"$tmp/$job.json")
}

# Sets $elapsed to the wall time of one run of $1 (run_ref / run_strata).
elapsed=""
timed() {
    local t0 t1
    t0=$(now)
    "$1"
    t1=$(now)
    elapsed=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.6f", b - a }')
}

# --- machine description -------------------------------------------------
cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name:[[:space:]]*//p' | head -n1 || true)
[[ -n $cpu ]] || cpu=$(sed -n 's/^model name[[:space:]]*:[[:space:]]*//p' /proc/cpuinfo 2>/dev/null | head -n1 || true)
echo "machine: ${cpu:-unknown CPU}, nproc $(nproc)"
if command -v clinfo >/dev/null 2>&1; then
    # e.g. "Platform Version   OpenCL 3.0 PoCL 5.0+debian  Linux, ..."
    pocl=$(clinfo 2>/dev/null | grep -i 'Platform Version' | grep -i pocl | head -n1 |
        sed 's/^[[:space:]]*Platform Version[[:space:]]*//' || true)
    if [[ -n $pocl ]]; then echo "pocl: $pocl"; fi
fi
echo "samples per run: $samples, repeats: $repeats"

# --- warm-up (untimed) ---------------------------------------------------
echo "warm-up ..." >&2
run_strata
run_ref

# --- timed, interleaved runs --------------------------------------------
ref_times=()
strata_times=()
for ((r = 1; r <= repeats; r++)); do
    if ((r % 2)); then order=(ref strata); else order=(strata ref); fi
    for which in "${order[@]}"; do
        timed "run_$which"
        if [[ $which == ref ]]; then
            ref_times+=("$elapsed")
            echo "  run $r reference: ${elapsed} s  estimate $(estimate_of "$ref_out")" >&2
        else
            strata_times+=("$elapsed")
            echo "  run $r strata:    ${elapsed} s  estimate $(estimate_of "$strata_json")" >&2
        fi
    done
done

ref_med=$(median "${ref_times[@]}")
strata_med=$(median "${strata_times[@]}")

awk -v n="$samples" -v r="$ref_med" -v s="$strata_med" \
    -v rl="${ref_times[*]}" -v sl="${strata_times[*]}" 'BEGIN {
    printf "reference: median %.3f s whole process, %.4g samples/s   (runs: %s)\n", r, n / r, rl
    printf "strata:    median %.3f s whole process, %.4g samples/s   (runs: %s)\n", s, n / s, sl
    printf "ratio strata/reference (median whole-process samples/s): %.3f\n", (n / s) / (n / r)
}'
