#!/usr/bin/env bash
# bench/genz/run.sh -- the Genz battery benchmark, from a fresh checkout.
#
# Usage: bench/genz/run.sh [BUILD_DIR] --battery SEEDS [battery.py options...]
#        (default build dir: build; e.g. bench/genz/run.sh build --battery 11 --quick,
#        or, for figures, fresh seeds: s=$(date +%s);
#        bench/genz/run.sh build --battery $s,$((s+1)),$((s+2)) --json genz.json)
#
# Needs GSL (Debian: apt-get install libgsl-dev) for build/bench/genz_gsl,
# and makes a virtualenv in bench/.venv with the vegas package from PyPI for
# the Python reference. strata itself never needs either.
set -euo pipefail
here=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)
root=$(cd -- "$here/../.." && pwd)
build=build
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then build=$1; shift; fi  # an option is not a build dir
case "$build" in /*) ;; *) build="$PWD/$build" ;; esac

cmake -S "$root" -B "$build" >/dev/null
cmake --build "$build" --target strata genz_gsl -j"$(nproc)" >/dev/null
if [ ! -x "$root/bench/.venv/bin/python" ]; then
  python3 -m venv "$root/bench/.venv"
  "$root/bench/.venv/bin/pip" install -q vegas numpy
fi
exec "$root/bench/.venv/bin/python" "$here/battery.py" --build "$build" "$@"
