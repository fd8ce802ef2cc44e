#!/usr/bin/env bash
# bench/genz/run.sh -- the Genz battery benchmark, from a fresh checkout.
#
# Usage: bench/genz/run.sh [BUILD_DIR] [battery.py options...]
#        (default build dir: build; e.g. bench/genz/run.sh build --seeds 10)
#
# Needs GSL (Debian: apt-get install libgsl-dev) for build/bench/genz_gsl,
# and makes a virtualenv in bench/.venv with the vegas package from PyPI for
# the Python reference. strata itself never needs either.
set -euo pipefail
here=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)
root=$(cd -- "$here/../.." && pwd)
build=${1:-build}
shift || true
case "$build" in /*) ;; *) build="$PWD/$build" ;; esac

cmake -S "$root" -B "$build" >/dev/null
cmake --build "$build" --target strata genz_gsl -j"$(nproc)" >/dev/null
if [ ! -x "$root/bench/.venv/bin/python" ]; then
  python3 -m venv "$root/bench/.venv"
  "$root/bench/.venv/bin/pip" install -q vegas numpy
fi
exec "$root/bench/.venv/bin/python" "$here/battery.py" --build "$build" "$@"
