#!/usr/bin/env bash
# bench/render/run.sh -- strata's render against Mitsuba 3 on the Cornell box.
#
# Usage: bench/render/run.sh [--no-build] [bench.py's options]   (README.md beside this file)
#
# Sets up what the benchmark needs, then runs bench/render/bench.py:
#   - Debian's libllvm19 (apt-get), since Mitsuba's llvm_ad_rgb needs LLVM >= 16
#     and Debian 12's default LLVM 15 aborts on the first render; drjit is
#     pointed at it with DRJIT_LIBLLVM_PATH (an existing value is kept);
#   - a virtualenv with mitsuba 3.9.1 (drjit 1.5.0) and numpy, in
#     ${STRATA_BENCH_CACHE:-${XDG_CACHE_HOME:-~/.cache}/strata-bench}/venv;
#   - strata itself (cmake -S . -B build; cmake --build build --target strata),
#     unless --no-build, --no-strata or --strata CMD is given.
# The virtualenv's bin/ goes first on PATH, so a --strata script with a
# `#!/usr/bin/env python3` line (bench/render/fake_strata.py) runs in it.

set -euo pipefail

die() {
    echo "run.sh: $*" >&2
    exit 1
}

here=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)
root=$(cd -- "$here/../.." && pwd)
cache=${STRATA_BENCH_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/strata-bench}
venv=$cache/venv
requirements=(mitsuba==3.9.1 drjit==1.5.0 "numpy>=1.24,<3")

build=1
args=()
for a in "$@"; do
    case $a in
    --no-build) build=0 ;;
    --no-strata | --strata | --strata=*) build=0; args+=("$a") ;;
    *) args+=("$a") ;;
    esac
done

sudo=()
if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || die "not root and no sudo: install libllvm19 (and python3-venv) by hand"
    sudo=(sudo)
fi
apt_install() {
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y "$@" ||
        { "${sudo[@]}" apt-get update && DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y "$@"; }
}

# libLLVM 19 for drjit's LLVM backend.
llvm_so() { dpkg -L libllvm19 2>/dev/null | grep -E '/libLLVM(-19)?\.so[.0-9]*$' | sort | tail -n 1; }
if [[ -z ${DRJIT_LIBLLVM_PATH:-} ]]; then
    so=$(llvm_so)
    if [[ -z $so || ! -e $so ]]; then
        echo "run.sh: installing libllvm19" >&2
        apt_install libllvm19 >&2
        so=$(llvm_so)
    fi
    [[ -n $so && -e $so ]] || die "libllvm19 is installed but its libLLVM .so was not found"
    export DRJIT_LIBLLVM_PATH=$so
fi

# The virtualenv, made again when the requirements change.
stamp=$venv/.strata-bench-requirements
if [[ ! -x $venv/bin/python || "$(cat "$stamp" 2>/dev/null)" != "${requirements[*]}" ]]; then
    python=${PYTHON:-python3}
    echo "run.sh: setting up $venv" >&2
    mkdir -p "$cache"
    if ! "$python" -m venv --clear "$venv" >&2; then
        apt_install python3-venv >&2
        "$python" -m venv --clear "$venv" >&2
    fi
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "${requirements[@]}" >&2
    echo "${requirements[*]}" >"$stamp"
fi
export PATH=$venv/bin:$PATH

if [[ $build -eq 1 ]]; then
    echo "run.sh: building strata" >&2
    cmake -S "$root" -B "$root/build" >&2
    cmake --build "$root/build" --target strata -j "$(nproc)" >&2
fi

exec "$venv/bin/python" "$here/bench.py" "${args[@]}"
