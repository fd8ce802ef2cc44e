#!/usr/bin/env bash
# The sanitizer guard: strata's host code (library, executable, tests) built
# in build-asan/ with AddressSanitizer and UndefinedBehaviorSanitizer
# (clang, Debug at -O1), and the unit and cli tests run under it. The
# kernels run inside the OpenCL driver and are not instrumented. Any error
# a sanitizer reports, a leak included, fails the test it happens in.
#
#   scripts/sanitize.sh               configure, build and test
#   scripts/sanitize.sh --configure   only configure build-asan/ (scripts/fuzz.sh
#                                     builds its target in the same tree)
#
# The device tests (ctest -L device) are left out: they are the library's
# calls into the OpenCL driver, which the cli tests also make through the
# executable, and under ASan they take longer than the rest together.
# STRATA_SANITIZE_LABELS="unit|cli|device" runs them too.
set -euo pipefail
cd "$(dirname "$0")/.."
CXX_BIN="${STRATA_SANITIZE_CXX:-clang++-15}"
C_BIN="${STRATA_SANITIZE_CC:-clang-15}"
LAUNCHER=()
if command -v ccache > /dev/null; then
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" \
  -DCMAKE_C_COMPILER="$C_BIN" -DCMAKE_CXX_COMPILER="$CXX_BIN" "${LAUNCHER[@]}" \
  -DSTRATA_SANITIZE=address,undefined -DSTRATA_FUZZ=ON \
  -DSTRATA_BUILD_BENCH=OFF -DSTRATA_BUILD_EXAMPLES=OFF > /dev/null
if [ "${1:-}" = "--configure" ]; then exit 0; fi

LABELS="${STRATA_SANITIZE_LABELS:-unit|cli}"
TARGETS=(strata strata_unit_tests strata_cli_tests strata_config_replay)
case "|$LABELS|" in *"|device|"*) TARGETS+=(strata_device_tests) ;; esac
cmake --build build-asan -j"$(nproc)" --target "${TARGETS[@]}"

# The same settings as scripts/fuzz.sh's run (tests/sanitize/options.sh).
. tests/sanitize/options.sh
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" \
  -L "^(${LABELS})$"
